"""`idfra check`: can this plan exist with these blocks, and does it stand?

Runs inventory allocation, geometry and the physics check, and reports per block.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel

from idfra.blocks import BlockSet
from idfra.geometry import analyse, resolve_heights
from idfra.inventory import Allocation, allocate
from idfra.physics import StabilityResult, check_stability, check_stable_in_order
from idfra.plan import AssemblyPlan


class BlockCheck(BaseModel):
    index: int
    name: str
    instance: str | None
    rotation_deg: tuple[float, float, float]
    supports: list[int | str]
    errors: list[str]
    warnings: list[str]
    displacement_mm: float | None
    rotation_change_rad: float | None


class CheckReport(BaseModel):
    ok: bool
    schema_ok: bool
    stable: bool | None
    stable_in_order: bool | None
    max_displacement_mm: float | None
    missing_blocks: list[str]
    blocks: list[BlockCheck]

    def json_object(self) -> dict[str, Any]:
        return self.model_dump(mode="json")


class PlanCheck(BaseModel):
    """The report plus what only humans read (details of each error and warning)."""

    report: CheckReport
    details: dict[int, list[str]]
    plan: AssemblyPlan


def check_plan(plan: AssemblyPlan, blockset: BlockSet, *, physics: bool = True) -> PlanCheck:
    """Allocate, analyse geometry and (unless ``physics`` is off) simulate a plan."""
    resolved = resolve_heights(plan)
    allocation: Allocation = allocate(resolved, blockset)
    geometry = analyse(resolved)
    stability: StabilityResult | None = None
    in_order: bool | None = None
    if physics and resolved.blocks:
        stability = check_stability(resolved)
        in_order = check_stable_in_order(resolved) if stability.stable else False
    blocks = []
    for block, alloc, geo in zip(resolved.blocks, allocation.blocks, geometry, strict=True):
        drift = stability.drifts[alloc.index] if stability else None
        blocks.append(
            BlockCheck(
                index=alloc.index,
                name=block.name,
                instance=None if alloc.missing else alloc.instance,
                rotation_deg=alloc.rotation_deg,
                supports=geo.supports,
                errors=geo.errors,
                warnings=geo.warnings,
                displacement_mm=round(drift.displacement_mm, 3) if drift else None,
                rotation_change_rad=round(drift.rotation_change_rad, 5) if drift else None,
            )
        )
    stable = stability.stable if stability else None
    ok = not allocation.missing_blocks and all(not b.errors for b in blocks) and stable is True
    report = CheckReport(
        ok=ok,
        schema_ok=True,
        stable=stable,
        stable_in_order=in_order,
        max_displacement_mm=round(stability.max_displacement_mm, 3) if stability else None,
        missing_blocks=allocation.missing_blocks,
        blocks=blocks,
    )
    return PlanCheck(report=report, details={g.index: g.details for g in geometry}, plan=resolved)
