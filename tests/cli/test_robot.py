"""`idfra execute` / `idfra trials`: the JSON objects and exit codes."""

from __future__ import annotations

import json
from functools import partial
from pathlib import Path

from tests.cli_runner import idfra

PLAN = [
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 50}, "position": {"x": 0, "y": 0}},
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25}, "position": {"x": 0, "y": 0}},
]


_idfra = partial(idfra, timeout=240)


def test_execute_prints_one_json_object_and_writes_execution_json(tmp_path: Path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(PLAN))
    out = tmp_path / "run"
    done = _idfra("execute", str(plan), "--blocks", "house", "--out", str(out), "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert set(result) == {
        "success", "blocks_correct", "blocks_total", "missing_blocks", "blocks", "events",
        "sim_seconds", "wall_seconds", "keyframes", "gif",
    }  # fmt: skip
    assert result["success"] and result["blocks_correct"] == 2
    assert set(result["blocks"][0]) == {
        "index", "name", "instance", "planned_mm", "final_mm", "error_mm",
        "orientation_error_rad", "ok",
    }  # fmt: skip
    stored = json.loads((out / "execution.json").read_text())
    assert stored["keyframes"] == result["keyframes"]
    assert all(Path(p).is_file() for p in result["keyframes"])


def test_execute_bad_input_is_one_line_and_exit_2(tmp_path: Path):
    done = _idfra("execute", str(tmp_path / "nope.json"), "--blocks", "house", "--json")
    assert done.returncode == 2
    assert done.stdout == ""
    assert len(done.stderr.strip().splitlines()) == 1
    assert "Traceback" not in done.stderr


def test_trials_in_two_processes(tmp_path: Path):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(PLAN[:1]))
    done = _idfra("trials", str(plan), "--blocks", "house", "--n", "2", "--workers", "2", "--json")
    assert done.returncode == 0, done.stderr
    result = json.loads(done.stdout)
    assert result["trials"] == 2 and result["success_pct"] == 100.0
    assert [t["seed"] for t in result["per_trial"]] == [0, 1]
    assert set(result) == {"trials", "blocks_correct_pct", "success_pct", "per_trial"}
