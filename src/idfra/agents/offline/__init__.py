"""Offline (rule-based) agents: the whole IDfRA loop with no model at all.

They fill the same four roles as the VLM agents (``idfra.agents.base``) from geometry and
physics instead of a model; resemblance is a rule-based shape score, and they say so.

Where things are:
    designer      the Designer: tries archetype variants, then simpler fallbacks
    keywords      target name -> archetype and traits (tables in ``keywords.toml``)
    archetypes/   the archetype registry; animals, buildings, furniture, vehicles, misc,
                  each builder beside its ``<Name>Proportions``
    compose       shared compositions: deck on legs, column, ring on top, ground fill
    roles         which block type plays which role (shape tests and pickers)
    scene         exact placement with buildability refusals, and the block pool
    orientations  a block type in an orientation (``Part``)
    colors        role colours and themes (tables in ``colors.toml``)
    judge, diagnosis, replanner, repairs, selector, score   the other three roles
    shapes        what a good design of each archetype has (``archetypes/shapes.toml``)
    moves         the design moves the Replanner searches

Public API:
    offline_agents(seed=0, lessons=None) -> Agents   the four roles, kind "offline"
    OfflineDesigner, OfflineJudge, OfflineReplanner, OfflineSelector
    archetype_for(target) -> str                the archetype a target name asks for
    PhysicalScore, score_check, score_record    the ranking the Replanner and Selector use
"""

from __future__ import annotations

from idfra.agents.base import Agents, Context
from idfra.agents.offline.archetypes import ARCHETYPES
from idfra.agents.offline.designer import OfflineDesigner
from idfra.agents.offline.judge import OfflineJudge
from idfra.agents.offline.keywords import archetype_for
from idfra.agents.offline.replanner import OfflineReplanner
from idfra.agents.offline.score import PhysicalScore, score_check, score_record
from idfra.agents.offline.selector import OfflineSelector
from idfra.lessons import LessonStore
from idfra.plan import AssemblyPlan


def designer_variants(ctx: Context) -> list[tuple[str, AssemblyPlan]]:
    """The Designer's plan starting from each variant of the target's archetype."""
    archetype = archetype_for(ctx.target)
    return [
        (f"{archetype}/{v}", OfflineDesigner(seed=v).design_for(ctx.target, ctx.blockset))
        for v in range(ARCHETYPES[archetype].variants)
    ]


def offline_agents(seed: int = 0, lessons: LessonStore | None = None) -> Agents:
    """The rule-based Designer, Judge, Replanner and Selector.

    Args:
        lessons: the lessons database the Designer and the Replanner's search consult
            (None: none).
    """
    return Agents(
        designer=OfflineDesigner(seed=seed, lessons=lessons),
        judge=OfflineJudge(),
        replanner=OfflineReplanner(lessons=lessons, variants=designer_variants),
        selector=OfflineSelector(),
        kind="offline",
    )


__all__ = [
    "OfflineDesigner",
    "OfflineJudge",
    "OfflineReplanner",
    "OfflineSelector",
    "PhysicalScore",
    "archetype_for",
    "designer_variants",
    "offline_agents",
    "score_check",
    "score_record",
]
