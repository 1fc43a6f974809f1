"""Repeated builds of one plan from different spawn layouts (the paper's Table II).

Each trial is a fresh world (its own PyBullet client, created inside the worker); nothing is
rendered. With ``workers > 1`` the trials go to one process pool per call, one trial at a
time to whichever worker is free. The workers are forked from the parent when that is safe
(Linux, one thread, no live PyBullet client here): imports are inherited, and a worker starts
in milliseconds. Otherwise they come from a forkserver that imported ``idfra.sim`` once per
interpreter, and only where neither exists from ``spawn`` (paying the imports per worker).
A trial's outcome depends on its seed only, never on the worker count.
"""

from __future__ import annotations

import multiprocessing
import sys
import threading
import time
from concurrent.futures import ProcessPoolExecutor
from typing import Any

from pydantic import BaseModel

from idfra.blocks import BlockSet
from idfra.bullet import pybullet
from idfra.outcome import ExecutionResult
from idfra.plan import AssemblyPlan
from idfra.sim.executor import execute_plan

_MAX_CLIENT_IDS = 1024  # PyBullet's MAX_PHYSICS_CLIENTS
_PRELOAD = ["idfra.sim.executor"]


class TrialOutcome(BaseModel):
    seed: int
    success: bool
    blocks_correct: int
    blocks_total: int
    # not in the ``trials`` JSON object: facts for tests and reports
    events: list[str] = []  # event types, in order
    errors_mm: list[float | None] = []  # per plan block (None: missing)


class TrialsResult(BaseModel):
    trials: int
    blocks_correct_pct: float
    success_pct: float
    per_trial: list[TrialOutcome]
    wall_seconds: float = 0.0

    def to_json(self) -> dict[str, Any]:
        """The ``idfra trials --json`` object."""
        return self.model_dump(
            mode="json",
            exclude={"wall_seconds": True, "per_trial": {"__all__": {"events", "errors_mm"}}},
        )


def _one_trial(plan: AssemblyPlan, blockset: BlockSet, seed: int) -> TrialOutcome:
    result: ExecutionResult = execute_plan(plan, blockset, seed=seed, record=False)
    return TrialOutcome(
        seed=seed,
        success=result.success,
        blocks_correct=result.blocks_correct,
        blocks_total=result.blocks_total,
        events=[e.type for e in result.events],
        errors_mm=[b.error_mm for b in result.blocks],
    )


def live_bullet_clients() -> int:
    """How many PyBullet clients this process has connected now."""
    return sum(
        bool(pybullet.getConnectionInfo(physicsClientId=i)["isConnected"])
        for i in range(_MAX_CLIENT_IDS)
    )


def _context() -> multiprocessing.context.BaseContext:
    methods = multiprocessing.get_all_start_methods()
    if (
        sys.platform.startswith("linux")
        and "fork" in methods
        and threading.active_count() == 1
        and live_bullet_clients() == 0
    ):
        return multiprocessing.get_context("fork")
    if "forkserver" in methods:
        context = multiprocessing.get_context("forkserver")
        context.set_forkserver_preload(_PRELOAD)
        return context
    return multiprocessing.get_context("spawn")


def run_trials(
    plan: AssemblyPlan, blockset: BlockSet, *, n: int = 10, seed: int = 0, workers: int = 1
) -> TrialsResult:
    """Build ``plan`` ``n`` times with seeds ``seed .. seed + n - 1``, ``workers`` at a time."""
    start = time.perf_counter()
    seeds = [seed + i for i in range(n)]
    if workers <= 1 or n <= 1:
        outcomes = [_one_trial(plan, blockset, s) for s in seeds]
    else:
        with ProcessPoolExecutor(max_workers=min(workers, n), mp_context=_context()) as pool:
            outcomes = list(pool.map(_one_trial, [plan] * n, [blockset] * n, seeds, chunksize=1))
    correct = sum(o.blocks_correct for o in outcomes)
    total = sum(o.blocks_total for o in outcomes)
    return TrialsResult(
        trials=n,
        blocks_correct_pct=round(100.0 * correct / total, 2) if total else 0.0,
        success_pct=round(100.0 * sum(o.success for o in outcomes) / n, 2) if n else 0.0,
        per_trial=outcomes,
        wall_seconds=round(time.perf_counter() - start, 3),
    )
