"""Table II: robot builds of the feasibility targets' designs, per method, with a mean row."""

from __future__ import annotations

from pathlib import Path

from idfra.experiment.results.designs import Design
from idfra.experiment.results.table2 import feasibility, write_table2
from tests.experiment.helpers import bloxnet_run


def test_each_method_and_target_is_built_and_the_mean_row_closes_the_table(tmp_path: Path):
    run = bloxnet_run(tmp_path / "bx", "Zebra", "giraffe")
    designs = [
        Design(method, target, "giraffe", 0, run, run / "final_plan.json", run / "x.png", 0.8)
        for method in ("idfra", "bloxnet")
        for target in ("Zebra", "Other")
    ]
    table = feasibility(designs, ["zebra"], trials=1, seed=0)
    assert [(r["method"], r["target"], r["trials"]) for r in table.rows] == [
        ("idfra", "Zebra", 1), ("bloxnet", "Zebra", 1),
    ]  # fmt: skip
    assert all(r["success_pct"] in (0.0, 100.0) for r in table.rows)
    assert [m["target"] for m in table.means] == ["mean", "mean"]
    assert table.means[0]["success_pct"] == table.rows[0]["success_pct"]
    write_table2(table, tmp_path)
    lines = (tmp_path / "table2.csv").read_text().splitlines()
    assert lines[0] == "method,target,blocks_correct_pct,success_pct,trials" and len(lines) == 5
    assert "| idfra | **mean** |" in (tmp_path / "table2.md").read_text()
