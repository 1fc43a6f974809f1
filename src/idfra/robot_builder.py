"""The loop's builder: the simulated UR5e builds each iteration's plan (paper §III-C).

It writes the executor's full result as ``execution.json`` in the iteration folder (paths
relative to that folder, so a run directory can move) and hands the agents a
``BuildSummary``: placement keyframes in build order, then the final views.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from idfra.agents.base import BlockOutcome, BuildSummary
from idfra.blocks import BlockSet
from idfra.plan import AssemblyPlan
from idfra.storage import write_json_atomic

EXECUTION_FILE = "execution.json"


def _relative(path: str | None, folder: Path) -> str | None:
    if path is None:
        return None
    try:
        return str(Path(path).resolve().relative_to(folder.resolve()))
    except ValueError:
        return str(path)


def summary_from_execution(data: dict[str, Any], folder: Path) -> BuildSummary:
    """The agents' view of an ``execution.json`` written in ``folder``."""
    frames = [folder / p for p in data.get("keyframes", [])]
    frames += [folder / p for p in (data.get("views") or {}).values()]
    outcomes = [
        BlockOutcome.model_validate(b)
        for b in data.get("blocks", [])
        if b.get("error_mm") is not None
    ]
    return BuildSummary(
        success=data["success"],
        blocks_correct=data["blocks_correct"],
        blocks_total=data["blocks_total"],
        missing_blocks=data.get("missing_blocks", []),
        blocks=outcomes,
        events=data.get("events", []),
        keyframes=frames,
        gif=folder / data["gif"] if data.get("gif") else None,
    )


def load_build(folder: Path) -> BuildSummary | None:
    path = folder / EXECUTION_FILE
    if not path.is_file():
        return None
    return summary_from_execution(json.loads(path.read_text(encoding="utf-8")), folder)


class RobotBuilder:
    """Builds plans with ``idfra.sim`` and records them in the iteration folder."""

    def build(
        self, plan: AssemblyPlan, blockset: BlockSet, *, seed: int, out_dir: Path, gif: bool
    ) -> BuildSummary:
        from idfra.sim.executor import execute_plan

        result = execute_plan(plan, blockset, seed=seed, out_dir=out_dir, gif=gif)
        data = result.to_json()
        data["keyframes"] = [_relative(p, out_dir) for p in data["keyframes"]]
        data["views"] = {k: _relative(v, out_dir) for k, v in data.get("views", {}).items()}
        data["gif"] = _relative(data.get("gif"), out_dir)
        write_json_atomic(out_dir / EXECUTION_FILE, data)
        return summary_from_execution(data, out_dir)
