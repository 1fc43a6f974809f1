"""What the Replanner changed from one plan to the next, as a person reads it.

Blocks are matched by name (repeated names in plan order); a matched block counts as moved
when its centre moved more than ``MOVE_TOL_MM``, recoloured when a colour channel changed
by more than ``COLOR_TOL``, and resized when its extents changed.
"""

from __future__ import annotations

import math
from collections import defaultdict
from dataclasses import dataclass, field

from idfra.plan import AssemblyPlan, PlacedBlock

MOVE_TOL_MM = 5.0
COLOR_TOL = 0.02  # colour channels are 0..1; below this two colours look the same
SIZE_TOL_MM = 0.5


@dataclass(frozen=True)
class Moved:
    name: str
    distance_mm: float


@dataclass
class PlanChanges:
    added: list[str] = field(default_factory=list)
    removed: list[str] = field(default_factory=list)
    moved: list[Moved] = field(default_factory=list)
    recoloured: list[str] = field(default_factory=list)
    resized: list[str] = field(default_factory=list)

    @property
    def unchanged(self) -> bool:
        return not (self.added or self.removed or self.moved or self.recoloured or self.resized)


def _centre(block: PlacedBlock) -> tuple[float, float, float]:
    return (block.position.x, block.position.y, block.position.z or 0.0)


def _label(block: PlacedBlock, index: int) -> str:
    return block.name or f"block {index + 1}"


def plan_changes(before: AssemblyPlan, after: AssemblyPlan) -> PlanChanges:
    """The differences from ``before`` to ``after`` (both with resolved heights)."""
    pending: dict[str, list[tuple[int, PlacedBlock]]] = defaultdict(list)
    for index, block in enumerate(before.blocks):
        pending[_label(block, index)].append((index, block))
    changes = PlanChanges()
    for index, block in enumerate(after.blocks):
        name = _label(block, index)
        if not pending[name]:
            changes.added.append(name)
            continue
        _, old = pending[name].pop(0)
        distance = math.dist(_centre(old), _centre(block))
        if distance > MOVE_TOL_MM:
            changes.moved.append(Moved(name, round(distance, 1)))
        if any(abs(a - b) > COLOR_TOL for a, b in zip(old.color, block.color, strict=True)):
            changes.recoloured.append(name)
        if old.shape != block.shape or any(
            abs(a - b) > SIZE_TOL_MM for a, b in zip(old.extents_mm, block.extents_mm, strict=True)
        ):
            changes.resized.append(name)
    for remaining in pending.values():
        changes.removed.extend(_label(block, index) for index, block in remaining)
    return changes
