"""``--workers K`` on this machine: K worker processes forked from the driver (no Ray). LLM tasks
run as threads of them (the request limiter the only bound), offline tasks one at a time each;
a worker killed mid-task fails that attempt, is replaced (a bounded number of times) and the
retry resumes the run; `close` stops every worker, bounded; no worker outlives its driver,
killed or interrupted."""

from __future__ import annotations

import json
import multiprocessing
import os
import signal
import subprocess
import threading
import time
from collections.abc import Callable, Iterator
from pathlib import Path
from typing import Any

import pytest

from idfra.experiment import parse_spec, plan_tasks, processes, run_experiment
from idfra.experiment.backends import Submission, open_backend
from idfra.experiment.processes import ProcessBackend
from idfra.experiment.runner import ProgressSink
from idfra.experiment.spec import ExperimentSpec
from idfra.experiment.tasks import Task, TaskSettings
from tests.cli.test_experiment import experiment_process
from tests.cli_runner import clean_env
from tests.cli_runner import idfra_in_process as idfra
from tests.evaluation.helpers import one_error_line
from tests.experiment.test_cluster import spec_file
from tests.experiment.test_local_ray import descendants
from tests.fake_openai_server import FakeOpenAIServer, Text
from tests.small_set import small_set_file, small_set_replies

KEY = {"OPENAI_API_KEY": "sk-processes-test"}


def body(folder: Path, *, agent: str, methods: list[str], targets: int, runs: int,
         url: str = "", max_requests: int = 1) -> dict[str, Any]:  # fmt: skip
    blocks = str(small_set_file(folder))
    return {
        "name": "processes",
        "targets": [{"target": t, "blocks": blocks} for t in ("tower", "table")[:targets]],
        "methods": methods,
        "runs": runs,
        "agent": agent,
        **({"model": "gpt-4o", "base_url": url} if agent == "llm" else {}),
        "max_concurrent_requests": max_requests,
        "idfra": {"iterations": 2, "gif": False},
        "bloxnet": {"candidates": 1, "corrections": 0},
        "recognition": {"n": [5], "trials": 1},
        "feasibility": {"targets": []},
    }


def alive(pid: int) -> bool:
    """Whether process ``pid`` runs (a zombie has ended)."""
    try:
        state = Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()[0]
    except (OSError, IndexError):
        return False
    return state != "Z"


def parent_of(pid: int) -> int:
    return int(Path(f"/proc/{pid}/stat").read_text().rsplit(") ", 1)[1].split()[1])


def wait_until(condition: Callable[[], bool], what: str, limit_s: float = 60.0) -> None:
    deadline = time.monotonic() + limit_s
    while not condition():
        assert time.monotonic() < deadline, f"no {what} within {limit_s} s"
        time.sleep(0.02)


@pytest.fixture
def held() -> Iterator[tuple[FakeOpenAIServer, threading.Event]]:
    """A server that holds every request until the event is set (then answers it)."""
    release = threading.Event()

    def reply(request: dict[str, Any]) -> Text:
        release.wait(timeout=120)
        return Text(small_set_replies(request))

    with FakeOpenAIServer(default=reply) as server:
        try:
            yield server, release
        finally:
            release.set()


def test_llm_tasks_run_as_threads_of_worker_processes_forked_from_the_driver(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    monkeypatch.setenv("OPENAI_API_KEY", KEY["OPENAI_API_KEY"])
    reply = lambda r: Text(small_set_replies(r), delay_s=0.3)  # noqa: E731
    with FakeOpenAIServer(default=reply) as server:
        spec = parse_spec(body(tmp_path, agent="llm", methods=["bloxnet"], targets=2, runs=2,
                               url=server.url, max_requests=4))  # fmt: skip
        root = tmp_path / "exp"
        backend = open_backend(TaskSettings.of(spec), root, 4, workers=2, address=None)
        assert isinstance(backend, ProcessBackend) and backend.started_s == 0.0
        pids = backend.pids()
        assert len(set(pids)) == 2 and {parent_of(p) for p in pids} == {os.getpid()}
        assert backend.capacity() == 2 * 6  # three tasks per request slot: 12 for 4 slots
        record = run_experiment(spec, root, backend=backend)
        most_in_flight = server.max_in_flight
    assert [t.status for t in record.tasks] == ["completed"] * 4
    assert [t.worker.pid for t in record.tasks if t.worker] == [pids[0], pids[1]] * 2
    assert {t.worker.node_id for t in record.tasks if t.worker} == {None}  # no Ray node
    assert most_in_flight == 4  # the four tasks asked at once
    assert not any(alive(p) for p in pids)  # the runner closed the backend


class Lines(ProgressSink):
    def __init__(self) -> None:
        self.lines: list[str] = []

    def finished(self, line: str) -> None:
        self.lines.append(line)


def test_a_worker_killed_mid_task_fails_the_attempt_and_a_new_worker_resumes_the_run(
    tmp_path: Path,
):
    spec = parse_spec(body(tmp_path, agent="offline", methods=["idfra"], targets=1, runs=1))
    root = tmp_path / "exp"
    [task] = plan_tasks(spec)
    first = task.run_dir(root) / "iterations" / "00"
    backend = ProcessBackend(TaskSettings.of(spec), root, 1, workers=2)
    assert backend.capacity() == 2  # offline: one task at a time per worker
    before = backend.pids()
    at_kill: dict[str, Any] = {}

    def kill_after_the_first_iteration() -> None:
        deadline = time.monotonic() + 120
        while not (first / "iteration.json").is_file():
            if time.monotonic() > deadline:
                return
            time.sleep(0.01)
        at_kill["files"] = {p: p.stat().st_mtime_ns for p in first.iterdir()}
        at_kill["finished"] = (task.run_dir(root) / "final_plan.json").is_file()
        os.kill(before[0], signal.SIGKILL)  # the one task went to the first (least busy) worker
        at_kill["killed"] = True

    watcher = threading.Thread(target=kill_after_the_first_iteration, daemon=True)
    watcher.start()
    sink = Lines()
    record = run_experiment(spec, root, backend=backend, progress=sink)
    watcher.join(timeout=10)
    assert at_kill.get("killed") and at_kill["finished"] is False  # killed mid-task
    [entry] = record.tasks
    assert (entry.status, entry.attempts, entry.error) == ("completed", 2, None)
    assert entry.worker is not None and entry.worker.pid not in before  # the new worker
    assert backend.replaced == 1
    lost = f"worker lost: process {before[0]} ended (killed by SIGKILL)"
    assert sink.lines == [
        f"failed: idfra 'tower' run 0 (attempt 1): {lost}: retrying",
        f"done: idfra 'tower' run 0 in {entry.seconds:.1f} s ($0.0000)",
    ]
    # the complete iteration was kept, the rest run once
    assert {p: p.stat().st_mtime_ns for p in first.iterdir()} == at_kill["files"]
    summary = json.loads((task.run_dir(root) / "run.json").read_text())
    assert [i["index"] for i in summary["iterations"]] == [0, 1]
    assert not any(alive(p) for p in [*before, entry.worker.pid])


def test_a_lost_worker_is_replaced_at_most_the_given_times_then_tasks_fail_at_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, held: tuple[FakeOpenAIServer, threading.Event]
):
    server, _ = held
    spec, task = _one_llm_bloxnet_task(tmp_path, monkeypatch, server)
    backend = ProcessBackend(TaskSettings.of(spec), tmp_path / "exp", 1, workers=1, replacements=1)
    try:
        seen = []
        for attempt in (1, 2):
            [pid] = backend.pids()
            seen.append(pid)
            asked = len(server.requests)
            backend.submit(Submission(task, attempt))
            wait_until(lambda a=asked: len(server.requests) > a, "request")  # under way
            os.kill(pid, signal.SIGKILL)
            submission, outcome = backend.next_finished()
            assert submission == Submission(task, attempt) and backend.pending() == 0
            assert (outcome.status, outcome.pid) == ("failed", pid)
            assert outcome.error == f"worker lost: process {pid} ended (killed by SIGKILL)"
        assert len(set(seen)) == 2 and backend.replaced == 1  # replaced once, then not
        assert backend.pids() == [] and backend.capacity() == 1
        backend.submit(Submission(task, 3))
        _, outcome = backend.next_finished()
        assert outcome.error == "no worker process left (1 replaced, all lost)"
    finally:
        backend.close()


def _one_llm_bloxnet_task(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, server: FakeOpenAIServer
) -> tuple[ExperimentSpec, Task]:
    """A spec of one LLM Blox-Net task against ``server``, and that task."""
    monkeypatch.setenv("OPENAI_API_KEY", KEY["OPENAI_API_KEY"])
    spec = parse_spec(body(tmp_path, agent="llm", methods=["bloxnet"], targets=1, runs=1,
                           url=server.url))  # fmt: skip
    [task] = plan_tasks(spec)
    return spec, task


def workers_of(backend: ProcessBackend) -> list[multiprocessing.process.BaseProcess]:
    ours = set(backend.pids())
    return sorted(
        (p for p in multiprocessing.active_children() if p.pid in ours),
        key=lambda p: backend.pids().index(p.pid or 0),
    )


def test_close_tells_idle_workers_to_stop_and_kills_one_that_does_not(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    monkeypatch.setattr(processes, "STOP_WAIT_S", 0.3)
    monkeypatch.setattr(processes, "TERMINATE_WAIT_S", 0.3)
    spec = parse_spec(body(tmp_path, agent="offline", methods=["idfra"], targets=1, runs=1))
    backend = ProcessBackend(TaskSettings.of(spec), tmp_path / "exp", 1, workers=2)
    workers = workers_of(backend)
    os.kill(workers[1].pid or 0, signal.SIGSTOP)  # SIGTERM waits until it is continued
    try:
        started = time.monotonic()
        backend.close()
        took = time.monotonic() - started
    finally:
        if workers[1].exitcode is None:
            os.kill(workers[1].pid or 0, signal.SIGKILL)
    assert [w.exitcode for w in workers] == [0, -signal.SIGKILL]  # stopped by itself; killed
    assert 0.6 <= took < 0.6 + processes.KILL_WAIT_S


def test_close_terminates_a_busy_worker_at_once(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch, held: tuple[FakeOpenAIServer, threading.Event]
):
    server, _ = held
    spec, task = _one_llm_bloxnet_task(tmp_path, monkeypatch, server)
    backend = ProcessBackend(TaskSettings.of(spec), tmp_path / "exp", 1, workers=1)
    [worker] = workers_of(backend)
    backend.submit(Submission(task, 1))
    wait_until(lambda: len(server.requests) > 0, "request")
    started = time.monotonic()
    backend.close()  # the task waits for its answer: no use waiting for it to end
    assert time.monotonic() - started < processes.STOP_WAIT_S
    assert worker.exitcode == -signal.SIGTERM


@pytest.mark.parametrize("how", ["driver killed", "ctrl-c"])
def test_no_worker_outlives_its_driver(
    tmp_path: Path, how: str, held: tuple[FakeOpenAIServer, threading.Event]
):
    server, _ = held
    spec = spec_file(tmp_path, body(tmp_path, agent="llm", methods=["bloxnet"], targets=2,
                                    runs=1, url=server.url, max_requests=2))  # fmt: skip
    process = subprocess.Popen(
        experiment_process("run", str(spec), "--out", str(tmp_path / "exp"), "--workers", "2",
                           "--json"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
        env=clean_env(KEY),
        # as at a terminal: Ctrl-C reaches it even where the suite runs as a background job
        # (which ignores SIGINT, and so would the command it starts)
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )  # fmt: skip
    workers: list[int] = []
    try:
        wait_until(lambda: len(server.requests) >= 2, "requests of both tasks", 120)
        workers += sorted(descendants(process.pid))
        assert len(workers) == 2 and all(parent_of(p) == process.pid for p in workers)
        if how == "driver killed":
            os.kill(process.pid, signal.SIGKILL)  # the driver alone: it cannot clean up
        else:
            os.killpg(process.pid, signal.SIGINT)  # a terminal's Ctrl-C: the whole group
        process.wait(timeout=60)  # (its output is short: no pipe fills)
        wait_until(lambda: not any(alive(p) for p in workers), "end of the workers", 10)
    finally:
        for pid in [process.pid, *workers]:  # whatever is left (the workers hold its stdout)
            if alive(pid):
                os.kill(pid, signal.SIGKILL)
        process.communicate(timeout=30)
    assert process.returncode == (-signal.SIGKILL if how == "driver killed" else 130)


@pytest.mark.parametrize(
    ("args", "expected"),
    [
        (["--workers", "2", "--backend", "dask"],
         "--backend must be one of processes, ray, got 'dask'"),
        (["--backend", "processes", "--address", "auto"],
         "--backend processes runs on this machine only"),
    ],
)  # fmt: skip
def test_a_bad_backend_exits_2_before_any_task(tmp_path: Path, args: list[str], expected: str):
    spec = spec_file(tmp_path, body(tmp_path, agent="offline", methods=["idfra"], targets=1,
                                    runs=1))  # fmt: skip
    out = tmp_path / "exp"
    assert expected in one_error_line(
        idfra("experiment", "run", str(spec), "--out", str(out), *args)
    )
    assert not out.exists()
