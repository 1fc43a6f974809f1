"""The Replanner (paper §III-B, re-planning): Replan → Order → Position, one conversation.

Replan writes a new plan from scratch from the target, the available blocks, the latest
feedback and every previous plan with its outcome (``history.format_history``); Order puts it
bottom-up; Position answers the plan file format with z. Temperatures 0.5, 0.5, 0.25.
Then the geometric snap (``snap.snap_heights``) sets z flush on the supports where the model
was nearly right, unless ``snap`` is off (the paper's behaviour: the model's z is kept).
What the snap did is kept per iteration in ``extras_for(index)`` for the iteration record.
"""

from __future__ import annotations

import json
from typing import Any

from idfra.agents.base import Context, IterationRecord
from idfra.agents.llm.history import format_history
from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.agents.llm.schemas import PlanAnswer
from idfra.agents.llm.snap import SNAP_TOL_MM, snap_heights
from idfra.config import TEMPERATURES, Temperatures
from idfra.lessons import LessonStore, lessons_text
from idfra.llm import LLMClient, assistant_message, system_message, user_message
from idfra.llm.messages import Message
from idfra.plan import AssemblyPlan
from idfra.reach import order_for_reach


class LLMReplanner:
    """Replanner over an LLM: three calls sharing one conversation."""

    def __init__(
        self,
        client: LLMClient,
        *,
        snap: bool = True,
        snap_tolerance_mm: float = SNAP_TOL_MM,
        temperatures: Temperatures = TEMPERATURES,
        lessons: LessonStore | None = None,
    ) -> None:
        """Args:
        lessons: the lessons database; its most relevant lessons go into the replan prompt.
        """
        self.lessons = lessons
        self.client = client
        self.snap = snap
        self.snap_tolerance_mm = snap_tolerance_mm
        self.temperatures = temperatures
        self._extras: dict[int, dict[str, Any]] = {}

    def extras_for(self, index: int) -> dict[str, Any]:
        """What to add to iteration ``index``'s record extras: ``{"snap": SnapReport}``."""
        return dict(self._extras.get(index, {}))

    def replan(self, ctx: Context, history: list[IterationRecord]) -> AssemblyPlan:
        if not history:
            raise ValueError("the Replanner needs at least one previous iteration")
        latest = history[-1]
        index = latest.index + 1
        key = f"replan-{index}"
        conversation: list[Message] = [
            system_message(render_prompt("replan_system")),
            user_message(
                render_prompt(
                    "replan_replan",
                    target=ctx.target,
                    available_blocks=available_blocks_json(ctx.blockset),
                    history=format_history(history, ctx.blockset),
                    latest_index=latest.index,
                    latest_feedback=_latest_feedback(latest),
                    lessons=lessons_text(self.lessons.lessons(), ctx.blockset)
                    if self.lessons
                    else "",
                )
            ),
        ]
        plan_text, _ = self.client.ask_text(
            conversation,
            stage="replan.replan",
            temperature=self.temperatures.replan,
            sample_key=key,
        )
        conversation += [assistant_message(plan_text), user_message(render_prompt("replan_order"))]
        order_text, _ = self.client.ask_text(
            conversation,
            stage="replan.order",
            temperature=self.temperatures.order,
            sample_key=key,
        )
        conversation += [
            assistant_message(order_text),
            user_message(render_prompt("replan_position")),
        ]
        answer, _ = self.client.ask_json(
            conversation,
            PlanAnswer,
            stage="replan.position",
            temperature=self.temperatures.position,
            sample_key=key,
        )
        plan, report = snap_heights(
            answer.plan(ctx.target), tolerance_mm=self.snap_tolerance_mm, enabled=self.snap
        )
        # the Order stage's order, unless a block would come down into one placed before it
        plan, order = order_for_reach(plan)
        self._extras[index] = {"snap": report.summary()}
        if order is not None:
            self._extras[index]["reachable_order"] = order
        return plan


def _latest_feedback(record: IterationRecord) -> str:
    if record.feedback is not None:
        return json.dumps(record.feedback.model_dump(), indent=2, ensure_ascii=False)
    why = record.failed or "the judge gave none"
    return json.dumps({"note": f"no assessment of this iteration ({why})"}, indent=2)
