"""experiment.json: written atomically, read back, and refused when it is not one."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import load_record, parse_spec, plan_tasks
from idfra.experiment.record import ExperimentRecord, TaskRecord, save_record, spec_json


def test_a_saved_record_reads_back_with_counts(tmp_path: Path):
    spec = parse_spec({"targets": ["giraffe"], "runs": 2, "agent": "offline"})
    tasks = [TaskRecord.of(task, tmp_path) for task in plan_tasks(spec)]
    tasks[0].status, tasks[1].status = "completed", "failed"
    save_record(tmp_path, ExperimentRecord(spec=spec_json(spec), tasks=tasks))
    record = load_record(tmp_path)
    assert record.counts() == {"total": 4, "completed": 1, "failed": 1}
    assert [t.run_dir for t in record.tasks] == [
        "runs/idfra/giraffe/0", "runs/idfra/giraffe/1",
        "runs/bloxnet/giraffe/0", "runs/bloxnet/giraffe/1",
    ]  # fmt: skip
    assert record.parsed_spec("x") == spec


def test_a_missing_or_foreign_record_is_bad_input(tmp_path: Path):
    with pytest.raises(InputError, match=r"not an experiment directory \(no experiment.json\)"):
        load_record(tmp_path)
    (tmp_path / "experiment.json").write_text('{"tasks": 3}')
    with pytest.raises(InputError, match=r"experiment.json: not an experiment record"):
        load_record(tmp_path)
