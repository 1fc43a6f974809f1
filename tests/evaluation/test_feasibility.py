"""`idfra evaluate feasibility`: the paper's Table II over several plans."""

from __future__ import annotations

import json
from pathlib import Path

from tests.cli_runner import idfra_in_process
from tests.evaluation.helpers import one_error_line, write_run

GIRAFFE_PLAN = Path(__file__).parents[2] / "examples" / "giraffe_plan.json"


def test_giraffe_plan_gives_one_row_and_the_mean_row_in_percent():
    done = idfra_in_process(
        "evaluate", "feasibility", str(GIRAFFE_PLAN), "--blocks", "giraffe", "--n", "2", "--json"
    )
    assert done.returncode == 0, done.stderr
    table = json.loads(done.stdout)
    assert set(table) == {"rows", "mean"}
    [row] = table["rows"]
    assert set(row) == {"name", "source", "blockset", "trials", "blocks_correct_pct", "success_pct"}
    assert row["trials"] == 2 and row["blockset"] == "giraffe"
    # exact perception: the robot builds the example giraffe in both trials
    assert (row["blocks_correct_pct"], row["success_pct"]) == (100.0, 100.0)
    assert table["mean"] == {
        "blocks_correct_pct": row["blocks_correct_pct"],
        "success_pct": row["success_pct"],
    }


def test_plan_file_without_blocks_and_missing_inputs_exit_2(tmp_path):
    assert "--blocks" in one_error_line(
        idfra_in_process("evaluate", "feasibility", str(GIRAFFE_PLAN))
    )
    assert "no such plan" in one_error_line(
        idfra_in_process(
            "evaluate", "feasibility", str(tmp_path / "none.json"), "--blocks", "giraffe"
        )
    )
    assert "not an idfra run directory" in one_error_line(
        idfra_in_process("evaluate", "feasibility", str(tmp_path))
    )


def test_unfinished_run_directory_is_bad_input(tmp_path):
    run = write_run(tmp_path / "run")
    summary = json.loads((run / "run.json").read_text())
    (run / "run.json").write_text(json.dumps({**summary, "final_plan": None}))
    assert "no final plan" in one_error_line(idfra_in_process("evaluate", "feasibility", str(run)))


def _cube(x: float, size: float = 25) -> dict:
    return {
        "name": f"cube at {x}",
        "shape": "cuboid",
        "dimensions": {"x": size, "y": size, "z": size if size == 25 else 10},
        "color": [1, 0, 0],
        "position": {"x": x, "y": 0},
        "yaw": 0,
    }


def test_rows_give_the_share_of_blocks_placed_and_of_builds_that_succeeded(tmp_path):
    one_cube = tmp_path / "one_cube.json"
    one_cube.write_text(json.dumps([_cube(0)]))
    half_missing = tmp_path / "half_missing.json"  # the 33 mm tile is not in the giraffe set
    half_missing.write_text(json.dumps([_cube(0), _cube(60, size=33)]))
    done = idfra_in_process(
        "evaluate", "feasibility", str(one_cube), str(half_missing),
        "--blocks", "giraffe", "--n", "2", "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    table = json.loads(done.stdout)
    rows = {row["name"]: row for row in table["rows"]}
    assert (rows["one_cube"]["blocks_correct_pct"], rows["one_cube"]["success_pct"]) == (100, 100)
    assert (rows["half_missing"]["blocks_correct_pct"], rows["half_missing"]["success_pct"]) == (
        50,
        0,
    )
    assert table["mean"] == {"blocks_correct_pct": 75.0, "success_pct": 50.0}
