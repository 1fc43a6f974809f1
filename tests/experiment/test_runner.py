"""The runner: a failure is retried once, then recorded, and the experiment goes on."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment import parse_spec, run_experiment
from idfra.experiment.backends import Submission
from idfra.experiment.runner import ProgressSink
from idfra.experiment.tasks import TaskOutcome


class ScriptedBackend:
    """Outcomes per task key, one per attempt, in order."""

    def __init__(self, script: dict[str, list[str]]) -> None:
        self.script = script
        self.queue: list[Submission] = []
        self.attempts: list[tuple[str, int]] = []
        self.closed = False
        self.limiter = None
        self.started_s = 0.0

    def submit(self, submission: Submission) -> None:
        self.queue.append(submission)

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        submission = self.queue.pop(0)
        self.attempts.append((submission.task.key, submission.attempt))
        status = self.script[submission.task.key].pop(0)
        error = None if status == "completed" else f"boom {submission.attempt}"
        return submission, TaskOutcome(status, 1.5, "host-a", 42, 0.25, error)  # type: ignore[arg-type]

    def pending(self) -> int:
        return len(self.queue)

    def close(self) -> None:
        self.closed = True


class Lines(ProgressSink):
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.advanced = 0

    def finished(self, line: str) -> None:
        self.lines.append(line)

    def advance(self) -> None:
        self.advanced += 1


def test_a_failed_task_is_retried_once_then_recorded_and_the_rest_goes_on(tmp_path: Path):
    spec = parse_spec({"targets": ["giraffe"], "runs": 1, "agent": "offline"})
    backend = ScriptedBackend(
        {"idfra/giraffe/0": ["failed", "completed"], "bloxnet/giraffe/0": ["failed", "failed"]}
    )
    sink = Lines()
    record = run_experiment(spec, tmp_path, backend=backend, progress=sink)  # type: ignore[arg-type]
    assert backend.attempts == [
        ("idfra/giraffe/0", 1),
        ("bloxnet/giraffe/0", 1),
        ("idfra/giraffe/0", 2),
        ("bloxnet/giraffe/0", 2),
    ]
    assert backend.closed and sink.advanced == 2
    saved = json.loads((tmp_path / "experiment.json").read_text())
    assert saved == record.model_dump(mode="json")
    idfra, bloxnet = saved["tasks"]
    assert idfra["status"] == "completed" and idfra["attempts"] == 2 and idfra["error"] is None
    assert idfra["worker"] == {"host": "host-a", "pid": 42, "max_rss_mb": None}
    assert idfra["cost_usd"] == 0.25
    assert idfra["run_dir"] == "runs/idfra/giraffe/0" and idfra["seconds"] == 1.5
    assert bloxnet["status"] == "failed" and bloxnet["error"] == "boom 2"
    assert sum("retrying" in line for line in sink.lines) == 2


def test_another_spec_in_the_same_directory_is_refused(tmp_path: Path):
    import pytest

    from idfra.errors import InputError

    spec = parse_spec({"targets": ["giraffe"], "runs": 1, "agent": "offline"})
    run_experiment(spec, tmp_path, backend=ScriptedBackend(  # type: ignore[arg-type]
        {"idfra/giraffe/0": ["completed"], "bloxnet/giraffe/0": ["completed"]}
    ))  # fmt: skip
    other = parse_spec({"targets": ["giraffe"], "runs": 2, "agent": "offline"})
    with pytest.raises(InputError, match=r"another spec \(differs in: runs\)"):
        run_experiment(other, tmp_path, backend=ScriptedBackend({}))  # type: ignore[arg-type]


def test_address_forms_are_checked_before_anything_starts():
    import pytest

    from idfra.errors import InputError
    from idfra.experiment.runner import check_address

    for good in (None, "auto", "ray://10.0.0.5:10001", "head-node:6379"):
        check_address(good)
    with pytest.raises(InputError, match=r"--address must be auto, ray://HOST:PORT"):
        check_address("ray:/head")
