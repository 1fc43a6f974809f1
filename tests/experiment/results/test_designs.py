"""The designs an evaluation compares: every completed task's selected plan, in task order,
with its render, and a run directory outside the experiment refused word for word."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.evaluation.runs import selected_design
from idfra.experiment.record import load_record
from idfra.experiment.results.designs import collect_designs
from tests.experiment.helpers import FIRST, LAST, experiment_dir, two_target_spec


@pytest.fixture
def exp(tmp_path: Path) -> Path:
    return experiment_dir(tmp_path / "exp", two_target_spec(None, 1), [(0, True, True)])


def test_each_completed_task_after_a_failed_one_gives_its_design(exp: Path):
    record = json.loads((exp / "experiment.json").read_text())
    record["tasks"][0]["status"] = "failed"
    (exp / "experiment.json").write_text(json.dumps(record))
    designs = collect_designs(load_record(exp), exp)
    tasks = record["tasks"][1:]
    assert [(d.method, d.target, d.blocks, d.run) for d in designs] == [
        (t["method"], t["target"], t["blocks"], t["run"]) for t in tasks
    ]
    assert {d.target for d in designs} == {FIRST, LAST}
    for design, task in zip(designs, tasks, strict=True):
        assert design.run_dir == exp / task["run_dir"]
        assert design.plan_path == selected_design(design.run_dir).plan_path
        assert design.render.is_file() and 0.0 < design.fill <= 1.0


def test_a_completed_task_whose_run_dir_leads_outside_is_refused_word_for_word(exp: Path):
    record = json.loads((exp / "experiment.json").read_text())
    record["tasks"][0]["run_dir"] = "../elsewhere"
    (exp / "experiment.json").write_text(json.dumps(record))
    loaded = load_record(exp)
    with pytest.raises(InputError) as caught:
        collect_designs(loaded, exp)
    assert str(caught.value) == (
        f"{exp / 'experiment.json'}: task {loaded.tasks[0].key}: its run directory "
        "'../elsewhere' is not a folder inside the experiment"
    )
