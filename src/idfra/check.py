"""`idfra check`: can this plan exist with these blocks, and does it stand?

Runs inventory allocation, geometry and the stability checks, and reports per block.
Stability is judged two ways (``Stability``): the simulation (``physics``: settle, measure
drift) and exact static equilibrium (``statics``: do contact forces exist?). With both, a
prefix of the build order that statics proves to stand is not simulated again, nor one it
shows to tip by more than ``PROVEN_MARGIN_MM``; a plan that statics proves far from tipping
as a whole (``proven``: ``PROVEN_MARGIN_MM``) is simulated only briefly (a longer run would
find it standing too: all its blocks are spawned at once).
"""

from __future__ import annotations

from dataclasses import replace
from enum import StrEnum
from typing import Any

from pydantic import BaseModel, Field

from idfra.blocks import BlockSet
from idfra.config import (
    CHECK_TOL_MM,
    CHECK_TOL_RAD,
    PHYSICS,
    PROVEN_MARGIN_MM,
    PROVEN_SETTLE_SECONDS,
    PROVEN_SOLVER_RESIDUAL_M_S,
)
from idfra.geometry import OVERLAP, analyse, resolve_heights
from idfra.inventory import Allocation, allocate, rotations_deg
from idfra.physics import (
    MAX_PREFIX_CHECK_BLOCKS,
    StabilityResult,
    check_stability,
    check_stable_in_order,
)
from idfra.plan import AssemblyPlan
from idfra.proven import far_from_tipping, margin_proof
from idfra.reach import UNREACHABLE, reachability, unreachable_detail
from idfra.robustness import FailingJoint, Robustness, assess
from idfra.stack_proof import PlanStatics, plan_statics
from idfra.statics import (
    Contact,
    EquilibriumResult,
    RigidBlock,
    check_equilibrium,
    prefix_equilibria,
)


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
    # statics margins: the structure built up to this block (``idfra.margins``)
    tilt_margin_deg: float | None = None
    placement_margin_mm: float | None = None

    @property
    def left_its_place(self) -> bool:
        """The simulation moved or turned it beyond the check's tolerance."""
        moved = self.displacement_mm is not None and self.displacement_mm > CHECK_TOL_MM
        turned = self.rotation_change_rad is not None and self.rotation_change_rad > CHECK_TOL_RAD
        return moved or turned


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
    tilt_margin_deg: float | None = None  # the whole plan; <= 0: no equilibrium
    placement_margin_mm: float | None = None  # the least over the blocks
    failing_contacts: list[FailingJoint] = Field(default_factory=list)
    failure: list[str] = Field(default_factory=list)  # the joints that open, in words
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
    found: PlanStatics | None,
    mode: Stability,
) -> bool | None:
    """Does every prefix of the build order stand? Statics alone, simulation alone, or the
    simulation on the prefixes that statics could not prove (none where statics shows a
    prefix tips by more than ``PROVEN_MARGIN_MM``: the simulation tips it too)."""
    prefixes = found.prefixes if found is not None else None
    if not mode.simulates:
        return all(p.equilibrium for p in prefixes) if prefixes is not None else None
    if stability is None or not stability.stable:
        return False if stability is not None else None
    if found is None:
        return check_stable_in_order(resolved)
    proven = [p.equilibrium for p in found.prefixes]
    return check_stable_in_order(
        resolved, proven=proven, falls=found.proof.tips_by(PROVEN_MARGIN_MM)
    )


# the brief run's solver (``PROVEN_SOLVER_RESIDUAL_M_S``)
BRIEF_PHYSICS = replace(PHYSICS, solver_residual_m_s=PROVEN_SOLVER_RESIDUAL_M_S)


def _simulate(
    plan: AssemblyPlan, found: PlanStatics | None, overlapping: bool, settle_falls: bool
) -> StabilityResult:
    """The whole-plan simulation: brief where statics proved the whole plan with room to
    spare (``proven.far_from_tipping``), in full otherwise (and whenever the brief run saw a
    block move). Blocks that interpenetrate (``overlapping``) get the full run: the
    simulation pushes them apart, slowly, which statics does not see."""
    if found is not None and not overlapping and far_from_tipping(found):
        brief = check_stability(plan, BRIEF_PHYSICS, max_seconds=PROVEN_SETTLE_SECONDS)
        if brief.stable:
            return brief
    return check_stability(plan, settle_falls=settle_falls)


def _entry(values: list[float], index: int) -> float | None:
    return values[index] if index < len(values) else None


def check_plan(
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    physics: bool = True,
    stability: Stability | str = Stability.BOTH,
    margins: bool = False,
    settle_falls: bool = True,
) -> PlanCheck:
    """Allocate, analyse geometry and (unless ``physics`` is off) judge stability.

    Args:
        stability: ``sim``, ``statics`` or ``both``; ``ok`` needs every check it names.
        margins: with statics, also the tilt and placement margins (``idfra.robustness``);
            the joints that open are named whenever statics finds no equilibrium.
        settle_falls: let a plan that falls come to rest in the simulation, so each block's
            displacement is where it ended; False stops at the first block that leaves
            tolerance (the same verdicts, sooner; displacements of that moment).
    """
    mode = Stability(stability)
    resolved = resolve_heights(plan)
    allocation: Allocation = allocate(resolved, blockset)
    geometry = analyse(resolved)
    result: StabilityResult | None = None
    prefixes: list[EquilibriumResult] | None = None
    whole: EquilibriumResult | None = None
    found: PlanStatics | None = None
    in_order: bool | None = None
    standing: list[bool] | None = None
    robust = Robustness()
    if physics and resolved.blocks and mode.solves_statics:
        statics: tuple[list[RigidBlock], list[Contact]] | None = None
        if len(resolved.blocks) <= MAX_PREFIX_CHECK_BLOCKS:
            # the margin proof first: where it holds, the whole plan needs no plain LP
            prove = margin_proof if mode.simulates else None
            found = plan_statics(resolved, solve_tipping_whole=False, prove_whole=prove)
            prefixes, whole = found.prefixes, found.prefixes[-1]
            statics = (found.blocks, found.contacts)
            standing = [p.equilibrium for p in prefixes]
        else:  # as the simulation: very large plans are judged whole only
            whole = check_equilibrium(resolved)
        robust = assess(resolved, standing, whole.equilibrium, margins=margins, statics=statics)
        if found is not None and found.proof.tips[-1] and not robust.moving:
            whole = found.solve_whole()  # no joint opens: the LP names what it cannot hold
    # the order search takes the prefixes statics solved
    reach = reachability(resolved, suggest=physics, prefix_standing=standing)
    for i in reach.unreachable:
        geometry[i].flag(geometry[i].errors, UNREACHABLE, unreachable_detail(resolved, i, reach))
    if physics and resolved.blocks:
        if mode.simulates:
            overlapping = any(OVERLAP in g.errors for g in geometry)
            result = _simulate(resolved, found, overlapping, settle_falls)
        in_order = _in_order(resolved, result, found, mode)
    # the blocks that move where the lowest joints open; the LP's residual if none opens
    unbalanced = robust.moving or (list(whole.unbalanced) if whole else [])
    blocks = []
    rotations = rotations_deg(allocation.blocks)
    for block, alloc, geo, rotation in zip(
        resolved.blocks, allocation.blocks, geometry, rotations, strict=True
    ):
        drift = result.drifts[alloc.index] if result else None
        blocks.append(
            BlockCheck(
                index=alloc.index,
                name=block.name,
                instance=None if alloc.missing else alloc.instance,
                rotation_deg=rotation,
                supports=geo.supports,
                errors=geo.errors,
                warnings=geo.warnings,
                displacement_mm=round(drift.displacement_mm, 3) if drift else None,
                rotation_change_rad=round(drift.rotation_change_rad, 5) if drift else None,
                balanced=None if whole is None else alloc.index not in unbalanced,
                tilt_margin_deg=_entry(robust.prefix_tilt_margin_deg, alloc.index),
                placement_margin_mm=_entry(robust.placement_margin_mm, alloc.index),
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
        unbalanced_blocks=unbalanced,
        equilibrium_in_order=all(p.equilibrium for p in prefixes) if prefixes else None,
        unreachable=reach.unreachable,
        suggested_order=reach.suggested_order,
        tilt_margin_deg=robust.tilt_margin_deg,
        placement_margin_mm=robust.least_placement_margin_mm,
        failing_contacts=robust.failing_contacts,
        failure=robust.failure,
    )
    return PlanCheck(report=report, details={g.index: g.details for g in geometry}, plan=resolved)


def with_margins(checked: PlanCheck, *, tilt: bool = True) -> PlanCheck:
    """``checked`` with the placement (and, with ``tilt``, the tilt) margins added: a check
    that solved statics without them; any other is returned as it is."""
    report = checked.report
    if report.equilibrium is None or report.placement_margin_mm is not None:
        return checked
    resolved = checked.plan
    standing = None
    if len(resolved.blocks) <= MAX_PREFIX_CHECK_BLOCKS:
        standing = [p.equilibrium for p in prefix_equilibria(resolved)]
    robust = assess(resolved, standing, report.equilibrium, margins=True, tilt=tilt)
    blocks = [
        block.model_copy(
            update={
                "tilt_margin_deg": _entry(robust.prefix_tilt_margin_deg, block.index),
                "placement_margin_mm": _entry(robust.placement_margin_mm, block.index),
            }
        )
        for block in report.blocks
    ]
    update = {
        "blocks": blocks,
        "tilt_margin_deg": robust.tilt_margin_deg,
        "placement_margin_mm": robust.least_placement_margin_mm,
    }
    return checked.model_copy(update={"report": report.model_copy(update=update)})
