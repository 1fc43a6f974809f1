"""The LLM-driven agents of the IDfRA loop (paper §III), over any OpenAI-compatible server.

Public API:
    llm_agents(client, *, build_facts=True, snap=True, image_detail="auto", max_keyframes=8)
        -> Agents(kind="llm", usage=<callable: the client's Usage snapshot>)
    LLMDesigner   description → plan → order → positions (stages "design.*"), temperature 0.5
    LLMJudge      keyframes + plan without names + missing blocks (stage "judge"), 0.4
    LLMReplanner  replan → order → position (stages "replan.*"), 0.5 / 0.5 / 0.25;
                  .extras_for(index) -> {"snap": SnapReport} for the iteration record
    LLMSelector   missing out, stable first, pairwise knockout in both orders ("select"), 0
    SideBySide    independent asks at once (a knockout round), in threads; answers in order
    snap_heights, SnapReport   the geometric snap of z onto the supports
    format_history             every previous plan, its outcome and feedback (Replanner input)
"""

from idfra.agents.base import Agents
from idfra.agents.llm.designer import LLMDesigner
from idfra.agents.llm.history import format_history
from idfra.agents.llm.judge import DEFAULT_MAX_KEYFRAMES, LLMJudge
from idfra.agents.llm.replanner import LLMReplanner
from idfra.agents.llm.selector import LLMSelector
from idfra.agents.llm.side_by_side import ONE_AT_A_TIME, SideBySide
from idfra.agents.llm.snap import SNAP_TOL_MM, SnapReport, snap_heights
from idfra.config import ImageDetail
from idfra.lessons import LessonStore
from idfra.llm import LLMClient

STAGES = (
    "design.description",
    "design.plan",
    "design.order",
    "design.positions",
    "judge",
    "replan.replan",
    "replan.order",
    "replan.position",
    "select",
)


def llm_agents(
    client: LLMClient,
    *,
    build_facts: bool = True,
    snap: bool = True,
    image_detail: ImageDetail = "auto",
    max_keyframes: int = DEFAULT_MAX_KEYFRAMES,
    lessons: LessonStore | None = None,
    side_by_side: SideBySide = ONE_AT_A_TIME,
) -> Agents:
    """The four roles over one client.

    Args:
        client: the model and server every agent asks.
        build_facts: give the Judge the simulator's measurements too (False: images only,
            as the paper).
        snap: set the Replanner's z flush on the supports where it is nearly right (False:
            the model's z, as the paper).
        image_detail: the vision detail of every image sent.
        max_keyframes: the most placement keyframes the Judge sees (final views come on top).
        lessons: the lessons database the Designer and Replanner are shown (None: none).
        side_by_side: how many independent asks (the Selector's) go to the server at once.
    """
    return Agents(
        designer=LLMDesigner(client, lessons=lessons),
        judge=LLMJudge(
            client, build_facts=build_facts, image_detail=image_detail, max_keyframes=max_keyframes
        ),
        replanner=LLMReplanner(client, snap=snap, lessons=lessons),
        selector=LLMSelector(client, image_detail=image_detail, side_by_side=side_by_side),
        kind="llm",
        usage=lambda: client.usage,
    )


__all__ = [
    "SNAP_TOL_MM",
    "STAGES",
    "LLMDesigner",
    "LLMJudge",
    "LLMReplanner",
    "LLMSelector",
    "SideBySide",
    "SnapReport",
    "format_history",
    "llm_agents",
    "snap_heights",
]
