"""Offline (rule-based) agents: the whole IDfRA loop with no model at all.

They fill the same four roles as the VLM agents (``idfra.agents.base``) from geometry and
physics instead of a model, and say plainly what they cannot judge (resemblance).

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

Public API:
    offline_agents(seed=0) -> Agents            the four roles, kind "offline"
    OfflineDesigner, OfflineJudge, OfflineReplanner, OfflineSelector
    archetype_for(target) -> str                the archetype a target name asks for
    PhysicalScore, score_check, score_record    the ranking the Replanner and Selector use
"""

from __future__ import annotations

from idfra.agents.base import Agents
from idfra.agents.offline.designer import OfflineDesigner
from idfra.agents.offline.judge import OfflineJudge
from idfra.agents.offline.keywords import archetype_for
from idfra.agents.offline.replanner import OfflineReplanner
from idfra.agents.offline.score import PhysicalScore, score_check, score_record
from idfra.agents.offline.selector import OfflineSelector


def offline_agents(seed: int = 0) -> Agents:
    """The rule-based Designer, Judge, Replanner and Selector."""
    return Agents(
        designer=OfflineDesigner(seed=seed),
        judge=OfflineJudge(),
        replanner=OfflineReplanner(),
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
    "offline_agents",
    "score_check",
    "score_record",
]
