"""The offline loop iterates: the design search raises the shape score, --patience stops a
run that changes nothing, and lessons are written each iteration.

The builder here places every block exactly where it was planned (a perfect robot), so
what is tested is the loop and the agents, fast; the real robot runs in test_run_offline.
"""

from __future__ import annotations

import dataclasses
import json
from pathlib import Path

from idfra.agents.base import BuildSummary
from idfra.agents.offline import OfflineReplanner, offline_agents
from idfra.blocks import BlockSet
from idfra.geometry import resolve_heights
from idfra.lessons import LessonStore
from idfra.pipeline import Loop, RunConfig, RunStore
from idfra.plan import AssemblyPlan
from tests.agents.builds import build_of, outcome


class PerfectRobot:
    """Every block ends exactly at its planned pose."""

    def build(
        self, plan: AssemblyPlan, blockset: BlockSet, *, seed: int, out_dir: Path, gif: bool
    ) -> BuildSummary:
        out_dir.mkdir(parents=True, exist_ok=True)
        outcomes = []
        for i, b in enumerate(resolve_heights(plan).blocks):
            assert b.position.z is not None
            at = (b.position.x, b.position.y, b.position.z)
            outcomes.append(outcome(i, b.name, at, at))
        return build_of(*outcomes)


def _run(tmp_path: Path, config: RunConfig, agents, lessons=None) -> dict:
    store = RunStore(tmp_path / "run")
    return Loop(config, agents, PerfectRobot(), store, lessons=lessons).run()


def _plan_file(tmp_path: Path) -> str:
    """Two cubes named for nothing a giraffe has: no move can make it one."""
    blocks = [
        {"name": f"cube {k}", "shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25},
         "position": {"x": -40 + 80 * k, "y": 0}}
        for k in range(2)
    ]  # fmt: skip
    path = tmp_path / "plan.json"
    path.write_text(json.dumps({"blocks": blocks}))
    return str(path)


def test_patience_stops_a_run_that_changes_nothing_and_says_why(tmp_path: Path) -> None:
    agents = dataclasses.replace(offline_agents(), replanner=OfflineReplanner())
    config = RunConfig(
        target="giraffe",
        blockset="giraffe",
        iterations=10,
        initial_plan=_plan_file(tmp_path),
        gif=False,
        patience=2,
    )
    summary = _run(tmp_path, config, agents)
    assert [it["index"] for it in summary["iterations"]] == [0, 1, 2]
    assert summary["stop"]["reason"].startswith("converged: 2 iterations in a row changed nothing")
    assert summary["stop"]["iterations_run"] == 3


def test_without_patience_every_iteration_runs(tmp_path: Path) -> None:
    agents = dataclasses.replace(offline_agents(), replanner=OfflineReplanner())
    config = RunConfig(
        target="giraffe",
        blockset="giraffe",
        iterations=4,
        initial_plan=_plan_file(tmp_path),
        gif=False,
        patience=0,
        agent="offline",
    )
    summary = _run(tmp_path, config, agents)
    assert len(summary["iterations"]) == 4
    assert summary["stop"]["reason"] == "completed the 4 iterations asked for"


def test_giraffe_search_raises_the_shape_score_and_records_the_move(tmp_path: Path) -> None:
    lessons = LessonStore(tmp_path / "lessons.sqlite")
    config = RunConfig(target="giraffe", blockset="giraffe", iterations=3, gif=False)
    summary = _run(tmp_path, config, offline_agents(lessons=lessons), lessons)
    root = tmp_path / "run"
    first = json.loads((root / "iterations/01/iteration.json").read_text())["extras"]
    assert first["move"]["kind"] == "add part"
    assert first["shape_score_after"] > first["shape_score_before"]
    scores = [
        json.loads((root / f"iterations/{i:02d}/feedback.json").read_text())["shape_score"]
        for i in range(len(summary["iterations"]))
    ]
    chosen = summary["selected_iteration"]
    assert scores[chosen] == max(scores) > scores[0]
    final = json.loads((root / "final_plan.json").read_text())
    assert any(b["name"].startswith(("ear", "horn", "ossicone")) for b in final["blocks"])
