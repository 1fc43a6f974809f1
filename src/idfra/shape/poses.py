"""Blocks as they stand: the poses a shape is scored from.

After a robot build, each block's centre and tilt come from the simulation's report; a
block that toppled is given the bounding box of a box tipped over its narrower side by
that angle (the report has the angle, not the axis). Without a build, a checked plan's
poses are the planned ones.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

from idfra.geometry import footprint, resolve_heights
from idfra.plan import AssemblyPlan, PlacedBlock

# a block tilted more than this, or more than this far below its planned height, is no
# longer part of the shape it was meant for (it toppled or dropped)
SHAPE_TILT_TOL_RAD = 0.3
SHAPE_DROP_TOL_MM = 10.0


@dataclass(frozen=True)
class BuiltBlock:
    """One block where it stands (plan frame, mm): centre and axis-aligned extents."""

    index: int
    name: str
    centre: tuple[float, float, float]
    extents: tuple[float, float, float]
    in_place: bool = True

    @property
    def bottom(self) -> float:
        return self.centre[2] - self.extents[2] / 2.0

    @property
    def top(self) -> float:
        return self.centre[2] + self.extents[2] / 2.0

    def span(self, axis: int) -> tuple[float, float]:
        half = self.extents[axis] / 2.0
        return self.centre[axis] - half, self.centre[axis] + half


def _planned_box(block: PlacedBlock) -> tuple[float, float, float]:
    minx, miny, maxx, maxy = footprint(block).bounds
    return (maxx - minx, maxy - miny, block.extents_mm[2])


def poses_from_plan(plan: AssemblyPlan) -> list[BuiltBlock]:
    """The planned poses (heights resolved): what a stable plan looks like when built."""
    out = []
    for index, block in enumerate(resolve_heights(plan).blocks):
        assert block.position.z is not None
        centre = (block.position.x, block.position.y, block.position.z)
        out.append(BuiltBlock(index, block.name, centre, _planned_box(block)))
    return out


def _tipped(box: tuple[float, float, float], tilt: float) -> tuple[float, float, float]:
    x, y, z = box
    c, s = abs(math.cos(tilt)), abs(math.sin(tilt))
    if x <= y:
        return (x * c + z * s, y, z * c + x * s)
    return (x, y * c + z * s, z * c + y * s)


def poses_from_build(plan: AssemblyPlan, outcomes: Sequence[object]) -> list[BuiltBlock]:
    """The poses the robot's build left: blocks it did not build are absent.

    Args:
        outcomes: per-block outcomes with ``index``, ``final_mm`` and
            ``orientation_error_rad`` (the executor's report).
    """
    resolved = resolve_heights(plan).blocks
    out = []
    for outcome in outcomes:
        index = getattr(outcome, "index", None)
        final = getattr(outcome, "final_mm", None)
        if not isinstance(index, int) or final is None or not 0 <= index < len(resolved):
            continue
        block = resolved[index]
        assert block.position.z is not None
        tilt = float(getattr(outcome, "orientation_error_rad", 0.0) or 0.0)
        box = _planned_box(block)
        if tilt > SHAPE_TILT_TOL_RAD:
            box = _tipped(box, tilt)
        centre = (float(final[0]), float(final[1]), float(final[2]))
        dropped = block.position.z - centre[2] > SHAPE_DROP_TOL_MM
        in_place = tilt <= SHAPE_TILT_TOL_RAD and not dropped
        out.append(BuiltBlock(index, block.name, centre, box, in_place))
    return out
