"""Table II: robot builds of the feasibility targets' designs, per method, with a mean row."""

from __future__ import annotations

from pathlib import Path

from idfra.experiment.results.designs import Design
from idfra.experiment.results.table2 import feasibility, table_of, write_table2
from idfra.sim.trials import TrialsResult
from tests.experiment.helpers import bloxnet_run


def builds(trials: int, blocks_pct: float, success_pct: float) -> TrialsResult:
    return TrialsResult(
        trials=trials, blocks_correct_pct=blocks_pct, success_pct=success_pct, per_trial=[]
    )


def test_each_method_and_target_is_built_and_the_mean_row_closes_the_table(tmp_path: Path):
    run = bloxnet_run(tmp_path / "bx", "Zebra", "giraffe")
    designs = [
        Design(method, target, "giraffe", 0, run, run / "final_plan.json", run / "x.png", 0.8)
        for method in ("idfra", "bloxnet")
        for target in ("Zebra", "Other")
    ]
    said: list[str] = []
    table = feasibility(designs, ["zebra"], trials=1, seed=0, say=said.append)
    # two 25 mm cubes, one on the other: the robot builds them every time
    assert table.rows == [
        {"method": "idfra", "target": "Zebra", "blocks_correct_pct": 100.0,
         "success_pct": 100.0, "trials": 1},
        {"method": "bloxnet", "target": "Zebra", "blocks_correct_pct": 100.0,
         "success_pct": 100.0, "trials": 1},
    ]  # fmt: skip
    assert said == [
        "table II: idfra 'Zebra' run 0: 1 builds",
        "table II: bloxnet 'Zebra' run 0: 1 builds",
    ]
    assert [m["target"] for m in table.means] == ["mean", "mean"]


def test_a_row_averages_its_runs_and_the_mean_row_averages_the_targets(tmp_path: Path):
    table = table_of(
        [
            ("idfra", "Zebra", [builds(4, 80.0, 100.0), builds(4, 60.0, 50.0)]),
            ("idfra", "Other", [builds(3, 40.0, 0.0)]),
            ("bloxnet", "Zebra", [builds(2, 90.0, 50.0)]),
        ]
    )
    assert table.rows == [
        {"method": "idfra", "target": "Zebra", "blocks_correct_pct": 70.0,
         "success_pct": 75.0, "trials": 8},
        {"method": "idfra", "target": "Other", "blocks_correct_pct": 40.0,
         "success_pct": 0.0, "trials": 3},
        {"method": "bloxnet", "target": "Zebra", "blocks_correct_pct": 90.0,
         "success_pct": 50.0, "trials": 2},
    ]  # fmt: skip
    assert table.means == [
        {"method": "idfra", "target": "mean", "blocks_correct_pct": 55.0,
         "success_pct": 37.5, "trials": 11},
        {"method": "bloxnet", "target": "mean", "blocks_correct_pct": 90.0,
         "success_pct": 50.0, "trials": 2},
    ]  # fmt: skip
    assert table_of([("idfra", "Zebra", [builds(3, 100 / 3, 200 / 3)])]).rows[0] == {
        "method": "idfra", "target": "Zebra", "blocks_correct_pct": 33.33,
        "success_pct": 66.67, "trials": 3,
    }  # fmt: skip
    write_table2(table, tmp_path)
    assert (tmp_path / "table2.csv").read_bytes() == (
        b"method,target,blocks_correct_pct,success_pct,trials\n"
        b"idfra,Zebra,70.0,75.0,8\n"
        b"idfra,Other,40.0,0.0,3\n"
        b"bloxnet,Zebra,90.0,50.0,2\n"
        b"idfra,mean,55.0,37.5,11\n"
        b"bloxnet,mean,90.0,50.0,2\n"
    )
    md = (tmp_path / "table2.md").read_text().splitlines()
    assert md[:4] == [
        "# Table II: physical feasibility (robot builds in simulation)",
        "",
        "| Method | Assembly Design | % Blocks Correctly Placed | % Assemblies Successful | "
        "trials |",
        "|---|---|---|---|---|",
    ]
    assert md[4:] == [
        "| idfra | Zebra | 70.00 | 75.00 | 8 |",
        "| idfra | Other | 40.00 | 0.00 | 3 |",
        "| bloxnet | Zebra | 90.00 | 50.00 | 2 |",
        "| idfra | **mean** | 55.00 | 37.50 | 11 |",
        "| bloxnet | **mean** | 90.00 | 50.00 | 2 |",
    ]


def test_no_completed_design_of_a_feasibility_target_says_so(tmp_path: Path):
    table = feasibility([], ["zebra"], trials=1, seed=0)
    assert table.rows == [] and table.means == []
    write_table2(table, tmp_path)
    assert (tmp_path / "table2.csv").read_text() == (
        "method,target,blocks_correct_pct,success_pct,trials\n"
    )
    assert (tmp_path / "table2.md").read_text().splitlines()[-1] == (
        "| - | no feasibility target has a completed design | - | - | - |"
    )


def test_the_mean_row_is_rounded_to_two_places():
    table = table_of(
        [
            ("idfra", "A", [builds(1, 10.01, 10.01)]),
            ("idfra", "B", [builds(1, 20.0, 0.0)]),
            ("idfra", "C", [builds(1, 0.0, 0.0)]),
        ]
    )
    # (10.01 + 20 + 0) / 3 = 10.0033..., (10.01 + 0 + 0) / 3 = 3.3366...
    assert table.means == [
        {"method": "idfra", "target": "mean", "blocks_correct_pct": 10.0,
         "success_pct": 3.34, "trials": 3},
    ]  # fmt: skip
