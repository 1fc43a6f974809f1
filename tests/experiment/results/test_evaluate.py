"""An experiment directory's results: summary.json, the survey pairs, Table I not assessed
without a model, Fig. 5 and Table II from hand-made runs."""

from __future__ import annotations

import json
import re
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import evaluate_experiment
from tests.experiment.helpers import FIRST, LAST, experiment_dir, two_target_spec


def test_without_a_model_table1_is_not_assessed_and_the_rest_is_written(
    tmp_path: Path, monkeypatch
):
    # the environment given decides, not the process's own
    monkeypatch.setenv("OPENAI_API_KEY", "sk-not-given")
    root = experiment_dir(
        tmp_path / "exp", two_target_spec(None, 1), [(0, True, True), (1, True, True)]
    )
    record = json.loads((root / "experiment.json").read_text())
    costs = {"idfra": [0.1234564, 0.2], "bloxnet": [0.0000004, 0.0000004]}
    for task in record["tasks"]:
        task["cost_usd"] = costs[task["method"]].pop(0)
    (root / "experiment.json").write_text(json.dumps(record))
    summary = evaluate_experiment(root, env={})
    assert set(summary) == {"spec", "tasks", "table1", "table2", "fig5", "cost_usd"}
    assert summary["tasks"] == {"total": 4, "completed": 4, "failed": 0}
    assert summary["table1"] == [] and summary["table2"] == []
    assert summary["fig5"] == {"iterations": [1], "mean": [0.0], "std": [0.0]}
    # each method's task costs summed, rounded to a millionth of a dollar at each step
    assert summary["cost_usd"] == {"idfra": 0.323456, "bloxnet": 0.0}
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
    evaluation = json.loads((results / "evaluation.json").read_text())
    assert {k: v for k, v in evaluation.items() if k != "renders"} == {
        "evaluator_model": None,
        "table1_assessed": False,
        "table1_reason": "no model server configured for the evaluator (set OPENAI_API_KEY, "
        "or give recognition.base_url or base_url in the spec)",
        "designer_model": None,
        "fig5_judge": "rules",
        "evaluation_cost_usd": 0.0,
    }
    assert [(r["method"], r["target"], r["run"], r["image"]) for r in evaluation["renders"]] == [
        (method, target, 0, f"results/renders/{method}/{slug}/0.png")
        for method in ("idfra", "bloxnet")
        for target, slug in ((FIRST, "aardvark-den"), (LAST, "zzyzx-tower"))
    ]  # in task order
    assert all(0.0 < r["fill"] <= 1.0 for r in evaluation["renders"])


def test_a_recorded_spec_that_no_longer_parses_is_bad_input_naming_the_experiment(
    tmp_path: Path,
):
    root = experiment_dir(tmp_path / "exp", two_target_spec(None, 1), [(0, True, True)])
    record = json.loads((root / "experiment.json").read_text())
    record["spec"]["runs"] = 0
    (root / "experiment.json").write_text(json.dumps(record))
    with pytest.raises(InputError, match=rf"^{re.escape(str(root))} \(spec\): runs: "):
        evaluate_experiment(root, env={})
    assert not (root / "results").exists()
