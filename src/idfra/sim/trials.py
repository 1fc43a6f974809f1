"""Repeated builds of one plan from different spawn layouts (the paper's Table II).

Each trial is a fresh world in its own process (spawn start method: safe on every platform,
and PyBullet state never crosses a fork); nothing is rendered.
"""

from __future__ import annotations

import multiprocessing
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from pydantic import BaseModel

from idfra.blocks import BlockSet
from idfra.plan import AssemblyPlan
from idfra.sim.executor import ExecutionResult, execute_plan


class TrialOutcome(BaseModel):
    seed: int
    success: bool
    blocks_correct: int
    blocks_total: int


class TrialsResult(BaseModel):
    trials: int
    blocks_correct_pct: float
    success_pct: float
    per_trial: list[TrialOutcome]
    wall_seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The issue's ``trials`` object."""
        return self.model_dump(mode="json", exclude={"wall_seconds"})


def _one_trial(plan: AssemblyPlan, blockset: BlockSet, seed: int) -> TrialOutcome:
    result: ExecutionResult = execute_plan(plan, blockset, seed=seed, record=False)
    return TrialOutcome(
        seed=seed,
        success=result.success,
        blocks_correct=result.blocks_correct,
        blocks_total=result.blocks_total,
    )


def run_trials(
    plan: AssemblyPlan, blockset: BlockSet, *, n: int = 10, seed: int = 0, workers: int = 1
) -> TrialsResult:
    """Build ``plan`` ``n`` times with seeds ``seed .. seed + n - 1``, ``workers`` at a time."""
    import time

    start = time.perf_counter()
    seeds = [seed + i for i in range(n)]
    if workers <= 1 or n <= 1:
        outcomes = [_one_trial(plan, blockset, s) for s in seeds]
    else:
        context = multiprocessing.get_context("spawn")
        with ProcessPoolExecutor(max_workers=min(workers, n), mp_context=context) as pool:
            outcomes = list(pool.map(_one_trial, [plan] * n, [blockset] * n, seeds))
    correct = sum(o.blocks_correct for o in outcomes)
    total = sum(o.blocks_total for o in outcomes)
    return TrialsResult(
        trials=n,
        blocks_correct_pct=round(100.0 * correct / total, 2) if total else 0.0,
        success_pct=round(100.0 * sum(o.success for o in outcomes) / n, 2) if n else 0.0,
        per_trial=outcomes,
        wall_seconds=round(time.perf_counter() - start, 3),
    )
