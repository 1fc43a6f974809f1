"""The loop's builder: the simulated UR5e builds each iteration's plan (paper §III-C).

It writes the executor's full result as ``execution.json`` in the iteration folder and
hands the agents a ``BuildSummary``: placement keyframes in build order, then the final
views.
"""

from __future__ import annotations

from pathlib import Path

from idfra.agents.base import BuildSummary
from idfra.blocks import BlockSet
from idfra.pipeline.run_files import build_summary, save_execution
from idfra.plan import AssemblyPlan


class RobotBuilder:
    """Builds plans with ``idfra.sim`` and records them in the iteration folder."""

    def build(
        self, plan: AssemblyPlan, blockset: BlockSet, *, seed: int, out_dir: Path, gif: bool
    ) -> BuildSummary:
        from idfra.sim.executor import execute_plan

        result = execute_plan(plan, blockset, seed=seed, out_dir=out_dir, gif=gif)
        return build_summary(save_execution(result, out_dir), out_dir)
