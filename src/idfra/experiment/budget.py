"""The cost guard: no new task starts once the spend recorded in experiment.json plus the
estimated cost of the tasks in flight reaches the spec's ``max_cost_usd``.

A task in flight is counted at its estimate less what it has already recorded (a resumed task
has paid for part of its work), so no dollar is counted twice.
"""

from __future__ import annotations

from dataclasses import dataclass

from idfra.errors import IdfraError
from idfra.experiment.estimate import estimate
from idfra.experiment.spec import ExperimentSpec, Method


class BudgetReached(IdfraError):
    """The cost guard held back tasks (exit code 1); a higher cap lets a rerun go on."""


def task_estimates_usd(spec: ExperimentSpec) -> dict[Method, float]:
    """The estimated model cost of one task of each method (its share of the spec's estimate)."""
    found = estimate(spec, evaluator=False)
    per_method = len(spec.target_entries()) * spec.runs
    return {
        method: sum(line.cost_usd for line in found.lines if line.what.startswith(method))
        / per_method
        for method in spec.methods
    }


@dataclass(frozen=True)
class CostGuard:
    """Whether one more task may start, given the recorded spend and the tasks in flight."""

    max_cost_usd: float | None
    estimates_usd: dict[Method, float]

    @classmethod
    def of(cls, spec: ExperimentSpec) -> CostGuard:
        return cls(spec.max_cost_usd, task_estimates_usd(spec) if spec.max_cost_usd else {})

    def in_flight_usd(self, running: list[tuple[Method, float]]) -> float:
        """The estimate still to spend of running tasks, each (method, cost recorded so far)."""
        if self.max_cost_usd is None:
            return 0.0
        return sum(max(0.0, self.estimates_usd[method] - spent) for method, spent in running)

    def allows(self, spent_usd: float, in_flight_usd: float) -> bool:
        return self.max_cost_usd is None or spent_usd + in_flight_usd < self.max_cost_usd
