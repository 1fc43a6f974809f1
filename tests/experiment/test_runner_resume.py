"""The runner's resume branches and what it reports, through a scripted in-process backend: a
task whose run directory was removed and a previously failed one run again, complete ones are
skipped whatever the record says, and each finished task gives one exact line."""

from __future__ import annotations

import dataclasses
import json
import os
import re
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import parse_spec, plan_tasks, run_experiment
from idfra.experiment.backends import Submission
from idfra.experiment.budget import BudgetReached
from idfra.experiment.record import ExperimentRecord, TaskRecord, save_record, spec_json
from idfra.experiment.runner import ProgressSink, RichProgress, check_address
from idfra.experiment.tasks import TaskOutcome
from tests.experiment.helpers import bloxnet_run, idfra_run
from tests.experiment.test_runner import ScriptedBackend

BOTH = {"targets": ["giraffe"], "runs": 1, "agent": "offline"}
IDFRA, BLOXNET = "idfra/giraffe/0", "bloxnet/giraffe/0"


class Watching(ScriptedBackend):
    """Also keeps experiment.json's task entries as they were saved when each task started,
    and the most tasks it held at once."""

    def __init__(self, root: Path, script: dict[str, list[str]], **kwargs: float) -> None:
        super().__init__(script, **kwargs)  # type: ignore[arg-type]
        self.root = root
        self.seen: list[list[dict[str, object]]] = []
        self.most = 0

    def submit(self, submission: Submission) -> None:
        saved = json.loads((self.root / "experiment.json").read_text())
        self.seen.append(
            [{k: t[k] for k in ("status", "attempts", "error")} for t in saved["tasks"]]
        )
        super().submit(submission)
        self.most = max(self.most, len(self.queue))


class Sink(ProgressSink):
    def __init__(self) -> None:
        self.calls: list[tuple[object, ...]] = []

    def start(self, total: int, done: int) -> None:
        self.calls.append(("start", total, done))

    def finished(self, line: str) -> None:
        self.calls.append(("line", line))

    def advance(self) -> None:
        self.calls.append(("advance",))

    def stop(self) -> None:
        self.calls.append(("stop",))


def recorded(root: Path, states: dict[str, tuple[str, int, str | None]]) -> None:
    """An experiment.json for BOTH whose tasks have the given (status, attempts, error)."""
    spec = parse_spec(BOTH)
    tasks = []
    for task in plan_tasks(spec):
        entry = TaskRecord.of(task, root)
        entry.status, entry.attempts, entry.error = states[task.key]  # type: ignore[assignment]
        tasks.append(entry)
    save_record(root, ExperimentRecord(spec=spec_json(spec), tasks=tasks))


def test_a_removed_run_directory_and_a_previously_failed_task_are_run_again(tmp_path: Path):
    # idfra: recorded complete, but its run directory is gone; bloxnet: failed twice before
    recorded(tmp_path, {IDFRA: ("completed", 1, None), BLOXNET: ("failed", 2, "boom 2")})
    backend = Watching(tmp_path, {IDFRA: ["completed"], BLOXNET: ["completed"]})
    said: list[str] = []
    record = run_experiment(parse_spec(BOTH), tmp_path, backend=backend, say=said.append)  # type: ignore[arg-type]
    assert backend.attempts == [(IDFRA, 1), (BLOXNET, 1)] and backend.closed
    # saved before anything started: the removed one pending, the failed one a new chance
    assert backend.seen[0] == [
        {"status": "pending", "attempts": 1, "error": None},
        {"status": "pending", "attempts": 0, "error": None},
    ]
    assert [(t.status, t.attempts, t.error) for t in record.tasks] == [
        ("completed", 1, None),
        ("completed", 1, None),
    ]
    assert said == []  # nothing was complete


def test_complete_run_directories_are_skipped_whatever_the_record_says(tmp_path: Path):
    spec = parse_spec(BOTH)
    idfra_task, bloxnet_task = plan_tasks(spec)
    idfra_run(idfra_task.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    bloxnet_run(bloxnet_task.run_dir(tmp_path), "giraffe", "giraffe")
    recorded(tmp_path, {IDFRA: ("failed", 2, "boom 2"), BLOXNET: ("pending", 0, None)})
    backend = ScriptedBackend({})
    said: list[str] = []
    sink = Sink()
    record = run_experiment(spec, tmp_path, backend=backend, progress=sink, say=said.append)  # type: ignore[arg-type]
    assert [t.status for t in record.tasks] == ["completed", "completed"]
    saved = json.loads((tmp_path / "experiment.json").read_text())
    assert [t["status"] for t in saved["tasks"]] == ["completed", "completed"]
    assert said == ["2 of 2 tasks already complete: skipped"]
    # nothing to do: the backend is never used, the progress bar never shown
    assert backend.attempts == [] and not backend.closed and sink.calls == []


def test_only_the_incomplete_task_runs_and_the_bar_starts_at_the_skipped_count(tmp_path: Path):
    spec = parse_spec(BOTH)
    idfra_task, _ = plan_tasks(spec)
    idfra_run(idfra_task.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    backend = ScriptedBackend({BLOXNET: ["failed", "completed"]})
    sink = Sink()
    said: list[str] = []
    run_experiment(spec, tmp_path, backend=backend, progress=sink, say=said.append)  # type: ignore[arg-type]
    assert backend.attempts == [(BLOXNET, 1), (BLOXNET, 2)]
    assert said == ["1 of 2 tasks already complete: skipped"]
    assert sink.calls == [
        ("start", 2, 1),
        ("line", "failed: bloxnet 'giraffe' run 0 (attempt 1): boom 1: retrying"),
        ("line", "done: bloxnet 'giraffe' run 0 in 1.5 s ($0.2500)"),
        ("advance",),
        ("stop",),
    ]


def test_each_finished_task_gives_one_line_and_a_task_failed_twice_is_recorded(tmp_path: Path):
    backend = ScriptedBackend({IDFRA: ["completed"], BLOXNET: ["failed", "failed"]}, cost_usd=0.5)
    sink = Sink()
    record = run_experiment(parse_spec(BOTH), tmp_path, backend=backend, progress=sink)  # type: ignore[arg-type]
    assert sink.calls == [
        ("start", 2, 0),
        ("line", "done: idfra 'giraffe' run 0 in 1.5 s ($0.5000)"),
        ("advance",),
        ("line", "failed: bloxnet 'giraffe' run 0 (attempt 1): boom 1: retrying"),
        ("line", "failed: bloxnet 'giraffe' run 0 (attempt 2): boom 2"),
        ("advance",),
        ("stop",),
    ]
    failed = record.tasks[1]
    assert (failed.status, failed.attempts, failed.error) == ("failed", 2, "boom 2")
    assert (failed.seconds, failed.cost_usd) == (1.5, 0.5)
    assert failed.worker is not None and failed.worker.model_dump() == {
        "host": "host-a",
        "pid": 42,
        "max_rss_mb": None,
        "node_id": "n1",
    }


def test_no_more_tasks_are_in_flight_than_the_backend_runs_at_once(tmp_path: Path):
    body = {**BOTH, "targets": ["giraffe", "house"], "runs": 2}
    keys = [t.key for t in plan_tasks(parse_spec(body))]
    one = Watching(tmp_path / "one", {k: ["completed"] for k in keys}, capacity=1)
    run_experiment(parse_spec(body), tmp_path / "one", backend=one)  # type: ignore[arg-type]
    assert one.most == 1 and one.attempts == [(k, 1) for k in keys]
    three = Watching(tmp_path / "three", {k: ["completed"] for k in keys}, capacity=3)
    run_experiment(parse_spec(body), tmp_path / "three", backend=three)  # type: ignore[arg-type]
    assert three.most == 3 and len(three.attempts) == 8


def test_a_backend_that_took_time_to_start_says_so(tmp_path: Path):
    backend = ScriptedBackend({IDFRA: ["completed"], BLOXNET: ["completed"]})
    backend.started_s = 2.46
    said: list[str] = []
    run_experiment(parse_spec(BOTH), tmp_path, backend=backend, say=said.append)  # type: ignore[arg-type]
    assert said == ["ray: started in 2.5 s"]


def test_a_retry_goes_first_in_the_queue(tmp_path: Path):
    body = {**BOTH, "runs": 2}
    first, *rest = [t.key for t in plan_tasks(parse_spec(body))]
    script = {first: ["failed", "completed"], **{k: ["completed"] for k in rest}}
    backend = ScriptedBackend(script, capacity=1)
    run_experiment(parse_spec(body), tmp_path, backend=backend)  # type: ignore[arg-type]
    assert backend.attempts == [(first, 1), (first, 2)] + [(k, 1) for k in rest]


class Measured(ScriptedBackend):
    """Its workers report a peak resident memory."""

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        submission, outcome = super().next_finished()
        return submission, dataclasses.replace(outcome, max_rss_mb=321.5)


def test_the_workers_peak_memory_is_recorded(tmp_path: Path):
    backend = Measured({IDFRA: ["completed"], BLOXNET: ["completed"]})
    record = run_experiment(parse_spec(BOTH), tmp_path, backend=backend)  # type: ignore[arg-type]
    assert [t.worker.max_rss_mb if t.worker else None for t in record.tasks] == [321.5, 321.5]


def test_the_spend_cap_message_says_the_cap_the_spend_and_what_was_not_started(tmp_path: Path):
    body = {**BOTH, "runs": 2, "max_cost_usd": 1.0}
    keys = [t.key for t in plan_tasks(parse_spec(body))]
    # one at a time, 0.6 each: the second starts at 0.6 spent, the third not at 1.2
    backend = ScriptedBackend({k: ["completed"] for k in keys}, capacity=1, cost_usd=0.6)
    with pytest.raises(BudgetReached) as caught:
        run_experiment(parse_spec(body), tmp_path, backend=backend)  # type: ignore[arg-type]
    assert str(caught.value) == (
        f"{tmp_path}: max_cost_usd $1 reached ($1.2000 recorded): 2 of 4 tasks not started; "
        "raise max_cost_usd in the spec and rerun the command to go on"
    )
    assert backend.attempts == [(k, 1) for k in keys[:2]]


def test_another_spec_is_refused_naming_every_setting_that_differs(tmp_path: Path):
    backend = ScriptedBackend({IDFRA: ["completed"], BLOXNET: ["completed"]})
    run_experiment(parse_spec(BOTH), tmp_path, backend=backend)  # type: ignore[arg-type]
    other = parse_spec({**BOTH, "runs": 2, "seed": 5})
    with pytest.raises(InputError) as caught:
        run_experiment(other, tmp_path, backend=ScriptedBackend({}))  # type: ignore[arg-type]
    assert str(caught.value) == (
        f"{tmp_path}: holds an experiment of another spec (differs in: runs, seed); "
        "rerun with the same spec or choose another --out"
    )


def test_host_names_of_any_case_are_addresses():
    for good in ("Head-Node:6379", "ray://HEAD.example:10001", "[::1]:6379"):
        check_address(good)
    for bad in ("head-node", "ray://head:", "head:123456", "http://head:6379"):
        with pytest.raises(InputError, match=r"--address must be auto"):
            check_address(bad)


def test_without_a_backend_one_worker_runs_the_tasks_in_this_process(tmp_path: Path):
    # runs/ is a file: each task fails at once, in this process
    (tmp_path / "runs").write_text("not a folder")
    said: list[str] = []
    record = run_experiment(parse_spec(BOTH), tmp_path, say=said.append)
    for entry in record.tasks:
        assert (entry.status, entry.attempts) == ("failed", 2)
        assert entry.error == f"InputError: {tmp_path / 'runs'}: is a file, not a folder"
        assert entry.worker is not None and entry.worker.pid == os.getpid()
        assert entry.worker.node_id is None
    assert said == []  # no Ray started


def test_the_rich_bar_counts_tasks_on_stderr_and_prints_lines_as_they_are(capsys):
    bar = RichProgress()
    bar.start(3, 1)
    bar.finished("[bold]done[/bold]: x")
    bar.advance()
    bar.stop()
    out, err = capsys.readouterr()
    line, final = err.splitlines()
    assert out == "" and line == "[bold]done[/bold]: x"  # no markup read into a line
    words = final.split()
    assert words[:3] == ["tasks", "━" * 26 + "╸", "2/3"] and words[4:] == ["ETA", "-:--:--"]
    assert re.fullmatch(r"\d+:\d\d:\d\d", words[3])
