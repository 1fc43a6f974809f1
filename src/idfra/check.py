"""`idfra check`: can this plan exist with these blocks, and does it stand?

Runs inventory allocation, geometry and the stability checks, and reports per block.
Stability is judged two ways (``Stability``): the simulation (``physics``: settle, measure
drift) and exact static equilibrium (``statics``: do contact forces exist?). With both, a
prefix of the build order that statics proves to stand is not simulated again.
"""

from __future__ import annotations

from enum import StrEnum
from typing import Any

from pydantic import BaseModel, Field

from idfra.blocks import BlockSet
from idfra.geometry import analyse, resolve_heights
from idfra.inventory import Allocation, allocate
from idfra.physics import (
    MAX_PREFIX_CHECK_BLOCKS,
    StabilityResult,
    check_stability,
    check_stable_in_order,
)
from idfra.plan import AssemblyPlan
from idfra.reach import UNREACHABLE, reachability, unreachable_detail
from idfra.statics import EquilibriumResult, check_equilibrium, prefix_equilibria


class Stability(StrEnum):
    """Which stability checks decide ``ok``."""

    SIM = "sim"
    STATICS = "statics"
    BOTH = "both"

    @property
    def simulates(self) -> bool:
        return self is not Stability.STATICS

    @property
    def solves_statics(self) -> bool:
        return self is not Stability.SIM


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
    balanced: bool | None = None  # statics: contact forces can hold this block


class CheckReport(BaseModel):
    ok: bool
    schema_ok: bool
    stable: bool | None
    stable_in_order: bool | None
    max_displacement_mm: float | None
    equilibrium: bool | None = None
    unbalanced_blocks: list[int] = Field(default_factory=list)
    equilibrium_in_order: bool | None = None
    # blocks the cup cannot lower straight down in plan order, and an order of the same
    # blocks that is reachable and in equilibrium at every step (when one was found)
    unreachable: list[int] = Field(default_factory=list)
    suggested_order: list[int] | None = None
    missing_blocks: list[str]
    blocks: list[BlockCheck]

    def json_object(self) -> dict[str, Any]:
        return self.model_dump(mode="json")


class PlanCheck(BaseModel):
    """The report plus what only humans read (details of each error and warning)."""

    report: CheckReport
    details: dict[int, list[str]]
    plan: AssemblyPlan


def _in_order(
    resolved: AssemblyPlan,
    stability: StabilityResult | None,
    prefixes: list[EquilibriumResult] | None,
    mode: Stability,
) -> bool | None:
    """Does every prefix of the build order stand? Statics alone, simulation alone, or the
    simulation on the prefixes that statics could not prove."""
    if not mode.simulates:
        return all(p.equilibrium for p in prefixes) if prefixes is not None else None
    if stability is None or not stability.stable:
        return False if stability is not None else None
    proven = [p.equilibrium for p in prefixes] if prefixes is not None else None
    return check_stable_in_order(resolved, proven=proven)


def check_plan(
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    physics: bool = True,
    stability: Stability | str = Stability.BOTH,
) -> PlanCheck:
    """Allocate, analyse geometry and (unless ``physics`` is off) judge stability.

    Args:
        stability: ``sim``, ``statics`` or ``both``; ``ok`` needs every check it names.
    """
    mode = Stability(stability)
    resolved = resolve_heights(plan)
    allocation: Allocation = allocate(resolved, blockset)
    geometry = analyse(resolved)
    reach = reachability(resolved, suggest=physics)
    for i in reach.unreachable:
        geometry[i].flag(geometry[i].errors, UNREACHABLE, unreachable_detail(resolved, i, reach))
    result: StabilityResult | None = None
    prefixes: list[EquilibriumResult] | None = None
    whole: EquilibriumResult | None = None
    in_order: bool | None = None
    if physics and resolved.blocks:
        if mode.solves_statics:
            if len(resolved.blocks) <= MAX_PREFIX_CHECK_BLOCKS:
                prefixes = prefix_equilibria(resolved)
                whole = prefixes[-1]
            else:  # as the simulation: very large plans are judged whole only
                whole = check_equilibrium(resolved)
        if mode.simulates:
            result = check_stability(resolved)
        in_order = _in_order(resolved, result, prefixes, mode)
    blocks = []
    for block, alloc, geo in zip(resolved.blocks, allocation.blocks, geometry, strict=True):
        drift = result.drifts[alloc.index] if result else None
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
                balanced=None if whole is None else alloc.index not in whole.unbalanced,
            )
        )
    stable = result.stable if result else None
    equilibrium = whole.equilibrium if whole else None
    physically_ok = (stable is True or not mode.simulates) and (
        equilibrium is True or not mode.solves_statics
    )
    ok = (
        not allocation.missing_blocks
        and all(not b.errors for b in blocks)
        and physics
        and bool(resolved.blocks)
        and physically_ok
    )
    report = CheckReport(
        ok=ok,
        schema_ok=True,
        stable=stable,
        stable_in_order=in_order,
        max_displacement_mm=round(result.max_displacement_mm, 3) if result else None,
        missing_blocks=allocation.missing_blocks,
        blocks=blocks,
        equilibrium=equilibrium,
        unbalanced_blocks=list(whole.unbalanced) if whole else [],
        equilibrium_in_order=all(p.equilibrium for p in prefixes) if prefixes else None,
        unreachable=reach.unreachable,
        suggested_order=reach.suggested_order,
    )
    return PlanCheck(report=report, details={g.index: g.details for g in geometry}, plan=resolved)
