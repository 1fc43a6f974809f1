"""The robot assembly test for feasibility (paper §IV-C, Table II), for several plans at once.

Each plan is built ``n`` times by the simulated UR5e from different spawn layouts
(`idfra.sim.trials.run_trials`); a row gives the % of blocks correctly placed and the % of
assemblies fully successful, and the mean row averages the rows (each plan weighs the same,
as the paper's table reads).
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from pydantic import BaseModel

from idfra.config import FEASIBILITY_BUILDS
from idfra.errors import InputError
from idfra.evaluation.runs import selected_design

if TYPE_CHECKING:
    from idfra.blocks import BlockSet
    from idfra.plan import AssemblyPlan

DEFAULT_TRIALS = FEASIBILITY_BUILDS


@dataclass(frozen=True)
class PlanEntry:
    """One plan to test: where it came from, its name in the table, its blocks."""

    source: str
    name: str
    plan: AssemblyPlan
    blockset: BlockSet


class FeasibilityRow(BaseModel):
    name: str
    source: str
    blockset: str
    trials: int
    blocks_correct_pct: float
    success_pct: float


class FeasibilityTable(BaseModel):
    rows: list[FeasibilityRow]
    mean: dict[str, float]  # blocks_correct_pct, success_pct over the rows


def resolve_plan(source: Path, blocks: str | None) -> PlanEntry:
    """A plan file (needs ``blocks``) or a run directory of either method (its final plan and
    block set)."""
    from idfra.blocks import load_blockset
    from idfra.plan import load_plan

    if source.is_dir():
        design = selected_design(source)
        plan = load_plan(design.plan_path)
        blockset_name = blocks or design.blockset
        if blockset_name is None:
            raise InputError(f"{source}: the run names no block set; pass --blocks")
        name = design.target or source.name
        return PlanEntry(str(source), name, plan, load_blockset(blockset_name))
    if not source.is_file():
        raise InputError(f"{source}: no such plan file or run directory")
    if blocks is None:
        raise InputError(f"{source}: a plan file needs --blocks SET (only a run names its own)")
    plan = load_plan(source)
    return PlanEntry(str(source), plan.target or source.stem, plan, load_blockset(blocks))


def feasibility_table(
    entries: list[PlanEntry],
    *,
    n: int = DEFAULT_TRIALS,
    seed: int = 0,
    workers: int = 1,
    say: Callable[[str], None] = lambda message: None,
) -> FeasibilityTable:
    """Table II: ``n`` robot builds per plan (seeds ``seed .. seed + n - 1``), and the mean."""
    from idfra.sim.trials import run_trials

    if n < 1:
        raise InputError(f"--n must be at least 1, got {n}")
    rows = []
    for entry in entries:
        say(f"{entry.name}: {n} builds of {len(entry.plan.blocks)} blocks")
        result = run_trials(entry.plan, entry.blockset, n=n, seed=seed, workers=workers)
        rows.append(
            FeasibilityRow(
                name=entry.name,
                source=entry.source,
                blockset=entry.blockset.name,
                trials=result.trials,
                blocks_correct_pct=result.blocks_correct_pct,
                success_pct=result.success_pct,
            )
        )
    count = len(rows)
    mean = {
        key: round(sum(getattr(row, key) for row in rows) / count, 2) if count else 0.0
        for key in ("blocks_correct_pct", "success_pct")
    }
    return FeasibilityTable(rows=rows, mean=mean)
