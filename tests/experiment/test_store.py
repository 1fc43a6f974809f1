"""The experiment directory's store: task run directories and results read confined to it."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment.record import load_record
from idfra.experiment.results.designs import collect_designs
from idfra.experiment.store import ExperimentStore
from tests.experiment.helpers import experiment_dir, two_target_spec


@pytest.fixture
def exp(tmp_path: Path) -> Path:
    return experiment_dir(tmp_path / "exp", two_target_spec(None, 1), [(0, True, True)])


def test_a_task_run_dir_is_found_only_inside_the_experiment(exp: Path, tmp_path: Path):
    store = ExperimentStore(exp)
    task = store.load_record().tasks[0]
    assert store.run_dir(task) == exp / task.run_dir
    (tmp_path / "outside").mkdir()
    (exp / "linked").symlink_to(tmp_path / "outside")
    for hostile in ("../outside", str(tmp_path / "outside"), "linked", "absent", "experiment.json"):
        assert store.run_dir(task.model_copy(update={"run_dir": hostile})) is None, hostile


def test_evaluation_refuses_a_completed_task_whose_run_dir_leads_outside(exp: Path):
    record = json.loads((exp / "experiment.json").read_text())
    record["tasks"][0]["run_dir"] = "../elsewhere"
    (exp / "experiment.json").write_text(json.dumps(record))
    with pytest.raises(InputError, match=r"experiment.json: task idfra/\.\./elsewhere: its run"):
        collect_designs(load_record(exp), exp)


def test_a_damaged_record_names_the_file(exp: Path):
    (exp / "experiment.json").write_bytes(b"\xff\xfe{")
    with pytest.raises(InputError, match=r"experiment.json: the file is UTF-16 text"):
        load_record(exp)
    (exp / "experiment.json").write_text('{"spec": {}, "tasks": [{"method": "idfra"}]}')
    with pytest.raises(InputError, match=r"experiment.json: not an experiment record \(field"):
        load_record(exp)
