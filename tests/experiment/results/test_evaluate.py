"""An experiment directory's results: summary.json, the survey pairs, Table I not assessed
without a model, Fig. 5 and Table II from hand-made runs."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment import evaluate_experiment
from tests.experiment.helpers import FIRST, LAST, experiment_dir, two_target_spec


def test_without_a_model_table1_is_not_assessed_and_the_rest_is_written(tmp_path: Path):
    root = experiment_dir(
        tmp_path / "exp", two_target_spec(None, 1), [(0, True, True), (1, True, True)]
    )
    summary = evaluate_experiment(root, env={})
    assert set(summary) == {"spec", "tasks", "table1", "table2", "fig5", "cost_usd"}
    assert summary["tasks"] == {"total": 4, "completed": 4, "failed": 0}
    assert summary["table1"] == [] and summary["table2"] == []
    assert summary["fig5"] == {"iterations": [1], "mean": [0.0], "std": [0.0]}
    assert summary["cost_usd"] == {"idfra": 0.0, "bloxnet": 0.0}
    results = root / "results"
    assert "not assessed: no model server configured" in (results / "table1.md").read_text()
    assert json.loads((results / "summary.json").read_text()) == summary
    pairs = json.loads((results / "survey" / "pairs.json").read_text())["pairs"]
    assert [(p["target"], p["run"]) for p in pairs] == [(FIRST, 0), (LAST, 0)]
    for pair in pairs:
        assert set(pair) == {"id", "target", "run", "left", "right"}
        assert {pair["left"]["method"], pair["right"]["method"]} == {"idfra", "bloxnet"}
        for side in ("left", "right"):
            assert (results / "survey" / pair[side]["image"]).is_file()
    again = evaluate_experiment(root, env={})
    assert again == summary
    assert json.loads((results / "survey" / "pairs.json").read_text())["pairs"] == pairs
