"""The Replanner's geometric snap: z flush on the supports, where the model was nearly right.

A model's z is often a few millimetres off (a gap the robot drops the block through, or an
overlap it cannot reach). In build order, each block's resting surface is the highest top
of the earlier blocks under its footprint (or the table): where the model's bottom lies
within ``SNAP_TOL_MM`` of that surface the block is moved onto it; further off, the model
meant something else (a wrong order, a block beside another) and its z is kept, so the
Judge and the check see the design as the model wrote it. A missing z is filled from the
supports. Every change is reported.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel, Field
from shapely.geometry import Polygon

from idfra.config import CONTACT_TOL_MM, MIN_CONTACT_AREA_MM2
from idfra.geometry import footprint
from idfra.plan import AssemblyPlan, PlacedBlock

SNAP_TOL_MM = 10.0  # a bottom this close to its resting surface is snapped onto it
SNAP_EPS_MM = 0.05  # smaller moves are rounding, not changes


class ZChange(BaseModel):
    step: int  # 1-based plan step
    name: str
    z_from: float | None  # None: the model gave no z
    z_to: float
    delta_mm: float
    rests_on: list[int | str]  # "table" or the steps below


class ZKept(BaseModel):
    step: int
    name: str
    z: float
    gap_mm: float  # model bottom minus resting surface: > 0 above it, < 0 inside it


class SnapReport(BaseModel):
    """What the snap did to one plan (recorded in the iteration's extras)."""

    enabled: bool = True
    tolerance_mm: float = SNAP_TOL_MM
    changed: list[ZChange] = Field(default_factory=list)
    kept: list[ZKept] = Field(default_factory=list)

    def summary(self) -> dict[str, Any]:
        return self.model_dump(mode="json")


def _round(value: float) -> float:
    return round(float(value), 2)


def snap_heights(
    plan: AssemblyPlan, *, tolerance_mm: float = SNAP_TOL_MM, enabled: bool = True
) -> tuple[AssemblyPlan, SnapReport]:
    """Set each z flush on its supports (build order) where the model was within tolerance.

    Args:
        plan: a plan whose z may be missing, slightly off, or right.
        tolerance_mm: the largest |bottom - resting surface| that is snapped.
        enabled: False keeps every z the model gave (the paper's behaviour) and only fills
            a missing one; the report still lists how far off each kept z is.

    Returns:
        The snapped plan and the report of every change and every z kept far off.
    """
    report = SnapReport(enabled=enabled, tolerance_mm=tolerance_mm if enabled else 0.0)
    blocks: list[PlacedBlock] = []
    prints: list[Polygon] = []
    tops: list[float] = []
    for index, block in enumerate(plan.blocks):
        shape = footprint(block)
        height = block.extents_mm[2]
        under = [
            j
            for j, other in enumerate(prints)
            if shape.intersection(other).area > MIN_CONTACT_AREA_MM2
        ]
        surface = max([0.0, *(tops[j] for j in under)])
        rests_on: list[int | str] = [j + 1 for j in under if abs(tops[j] - surface) <= 1e-6]
        if surface <= CONTACT_TOL_MM and not rests_on:
            rests_on = ["table"]
        target_z = surface + height / 2.0
        z = block.position.z
        gap = None if z is None else z - height / 2.0 - surface
        if z is None or (enabled and gap is not None and abs(gap) <= tolerance_mm):
            if z is None or abs(z - target_z) > SNAP_EPS_MM:
                report.changed.append(
                    ZChange(
                        step=index + 1,
                        name=block.name,
                        z_from=None if z is None else _round(z),
                        z_to=_round(target_z),
                        delta_mm=_round(target_z - (z if z is not None else target_z)),
                        rests_on=rests_on,
                    )
                )
            block = block.with_z(target_z)
        elif gap is not None and abs(gap) > SNAP_EPS_MM:
            report.kept.append(
                ZKept(step=index + 1, name=block.name, z=_round(z), gap_mm=_round(gap))
            )
        assert block.position.z is not None
        blocks.append(block)
        prints.append(shape)
        tops.append(block.position.z + height / 2.0)
    return plan.model_copy(update={"blocks": blocks}), report
