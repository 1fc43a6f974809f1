"""Run an experiment: every task once, skipping complete ones, retrying a failure once.

The driver owns ``experiment.json`` (rewritten atomically as each task ends); the workers own
their run directories. Rerunning the same spec into the same directory skips complete tasks
and resumes partial ones.
"""

from __future__ import annotations

from collections.abc import Callable
from pathlib import Path
from typing import Any

from idfra.errors import InputError
from idfra.experiment.backends import (
    LOCAL_BACKENDS,
    Backend,
    LocalBackend,
    Submission,
    open_backend,
)
from idfra.experiment.budget import BudgetReached, CostGuard
from idfra.experiment.estimate import serial_answers
from idfra.experiment.record import (
    RECORD_FILE,
    ExperimentRecord,
    TaskRecord,
    WorkerInfo,
    load_record,
    save_record,
    spec_json,
)
from idfra.experiment.spec import ExperimentSpec
from idfra.experiment.tasks import Task, TaskOutcome, TaskSettings, is_complete, plan_tasks
from idfra.storage import make_dirs

MAX_ATTEMPTS = 2  # a failed task is retried once
RESUMABLE_KEYS = frozenset({"max_cost_usd"})  # a rerun may change these and still resume


def prepare_record(spec: ExperimentSpec, root: Path) -> ExperimentRecord:
    """The record to continue: a new one, or the directory's own for the same spec.

    Raises:
        InputError: the directory holds an experiment of another spec.
    """
    tasks = plan_tasks(spec)
    fresh = [TaskRecord.of(task, root) for task in tasks]
    if not (root / RECORD_FILE).is_file():
        return ExperimentRecord(spec=spec_json(spec), tasks=fresh)
    record = load_record(root)
    wanted = spec_json(spec)
    changed = sorted(
        k for k in {*record.spec, *wanted}
        if k not in RESUMABLE_KEYS and record.spec.get(k) != wanted.get(k)
    )  # fmt: skip
    if changed:
        raise InputError(
            f"{root}: holds an experiment of another spec (differs in: {', '.join(changed)}); "
            "rerun with the same spec or choose another --out"
        )
    record.spec = wanted  # a new cost cap is the one recorded
    known = {t.run_dir: t for t in record.tasks}
    record.tasks = [known.get(t.run_dir, t) for t in fresh]
    return record


class ProgressSink:
    """Where the runner reports: a bar (done/total, ETA) and a line per finished task."""

    def start(self, total: int, done: int) -> None: ...

    def finished(self, line: str) -> None: ...

    def advance(self) -> None: ...

    def stop(self) -> None: ...


class RichProgress(ProgressSink):
    """A rich progress bar on stderr."""

    def __init__(self) -> None:
        from rich.console import Console
        from rich.progress import (
            BarColumn,
            MofNCompleteColumn,
            Progress,
            TextColumn,
            TimeElapsedColumn,
            TimeRemainingColumn,
        )

        self.console = Console(stderr=True, markup=False, highlight=False)
        self.bar = Progress(
            TextColumn("tasks"),
            BarColumn(),
            MofNCompleteColumn(),
            TimeElapsedColumn(),
            TextColumn("ETA"),
            TimeRemainingColumn(),
            console=self.console,
            transient=False,
        )
        self.task_id: Any = None

    def start(self, total: int, done: int) -> None:
        self.bar.start()
        self.task_id = self.bar.add_task("tasks", total=total, completed=done)

    def finished(self, line: str) -> None:
        self.bar.console.print(line)

    def advance(self) -> None:
        self.bar.advance(self.task_id)

    def stop(self) -> None:
        self.bar.stop()


def run_experiment(
    spec: ExperimentSpec,
    root: Path,
    *,
    workers: int = 1,
    address: str | None = None,
    progress: ProgressSink | None = None,
    say: Callable[[str], None] = lambda message: None,
    backend: Backend | None = None,
    local: LocalBackend = "processes",
) -> ExperimentRecord:
    """Every task of ``spec`` into ``root``; returns the final record.

    At most ``backend.capacity()`` tasks are in flight, and none starts while the cost guard
    (``max_cost_usd``) holds it back. With ``agent = "llm"`` the tasks start longest chain of
    answers first (``estimate.serial_answers``: the spec's order among equals), so the tasks
    that set the end of the run are the oldest, served first for request slots and the CPU.
    ``workers`` > 1 without ``address`` runs on this machine in worker processes (``local =
    "processes"``) or on a local Ray (``"ray"``).
    ``backend`` replaces the one ``workers``, ``address`` and ``local`` choose (tests script
    outcomes).

    Raises:
        InputError: the directory holds another spec; bad ``--workers`` / ``--address``.
        BudgetReached: the cost guard held back tasks (the record says which are pending).
    """
    root = Path(root)
    make_dirs(root)
    record = prepare_record(spec, root)
    sink = progress or ProgressSink()
    tasks = plan_tasks(spec)
    for task in tasks:
        entry = record.find(task, root)
        if is_complete(task, root):
            entry.status = "completed"
        elif entry.status == "completed":  # its run directory was removed: run it again
            entry.status = "pending"
        if entry.status == "failed":  # a new command gives a failed task a new chance
            entry.status, entry.attempts, entry.error = "pending", 0, None
    save_record(root, record)
    todo = [t for t in tasks if record.find(t, root).status != "completed"]
    if spec.agent == "llm":  # the longest chains of answers first: they set the end
        todo.sort(key=lambda t: -serial_answers(spec, t.method))
    done = len(tasks) - len(todo)
    if done:
        say(f"{done} of {len(tasks)} tasks already complete: skipped")
    if not todo:
        return record
    backend = backend or open_backend(
        TaskSettings.of(spec),
        root,
        spec.max_concurrent_requests,
        workers=workers,
        address=address,
        local=local,
    )
    if backend.started_s:
        say(f"ray: started in {backend.started_s:.1f} s")
    guard = CostGuard.of(spec)
    queue = [Submission(task, 1) for task in todo]
    running: list[Task] = []
    sink.start(len(tasks), done)
    try:
        while queue or running:
            while queue and len(running) < backend.capacity():
                if not guard.allows(
                    _spent_usd(record), _in_flight_usd(guard, record, running, root)
                ):
                    break
                submission = queue.pop(0)
                backend.submit(submission)
                running.append(submission.task)
            if not running:
                break  # the cost guard holds back what is left
            submission, outcome = backend.next_finished()
            running.remove(submission.task)
            line = _record_outcome(record.find(submission.task, root), submission, outcome)
            if outcome.status == "failed" and submission.attempt < MAX_ATTEMPTS:
                sink.finished(f"{line}: retrying")
                queue.insert(0, Submission(submission.task, submission.attempt + 1))
            else:
                sink.finished(line)
                sink.advance()
            save_record(root, record)
    finally:
        sink.stop()
        backend.close()
    if queue:
        raise BudgetReached(
            f"{root}: max_cost_usd ${spec.max_cost_usd:g} reached (${_spent_usd(record):.4f} "
            f"recorded): {len(queue)} of {len(tasks)} tasks not started; raise max_cost_usd "
            "in the spec and rerun the command to go on"
        )
    return record


def _spent_usd(record: ExperimentRecord) -> float:
    return sum(t.cost_usd for t in record.tasks)


def _in_flight_usd(
    guard: CostGuard, record: ExperimentRecord, running: list[Task], root: Path
) -> float:
    return guard.in_flight_usd([(t.method, record.find(t, root).cost_usd) for t in running])


def _record_outcome(entry: TaskRecord, submission: Submission, outcome: TaskOutcome) -> str:
    entry.status = outcome.status
    entry.seconds = outcome.seconds
    entry.worker = WorkerInfo(
        host=outcome.host, pid=outcome.pid, max_rss_mb=outcome.max_rss_mb, node_id=outcome.node_id
    )
    entry.cost_usd = outcome.cost_usd
    entry.attempts = submission.attempt
    entry.error = outcome.error
    task: Task = submission.task
    what = f"{task.method} {task.target!r} run {task.run}"
    if outcome.status == "completed":
        return f"done: {what} in {outcome.seconds:.1f} s (${outcome.cost_usd:.4f})"
    return f"failed: {what} (attempt {submission.attempt}): {outcome.error}"


def check_address(address: str | None) -> None:
    """``--address``: "auto", "ray://HOST:PORT" or "HOST:PORT" (Ray's own forms).

    Raises:
        InputError: anything else.
    """
    import re

    if address is None or address == "auto":
        return
    if re.fullmatch(r"(ray://)?[A-Za-z0-9_.\-\[\]:]+:\d{1,5}", address):
        return
    raise InputError(f"--address must be auto, ray://HOST:PORT or HOST:PORT, got {address!r}")


def check_backend(backend: str | None, address: str | None) -> LocalBackend:
    """``--backend``: "processes" (also when left out) or "ray"; with ``--address`` only "ray"
    or none (a cluster is Ray's).

    Raises:
        InputError: anything else.
    """
    if backend is None:
        return "processes"  # --address ignores it
    for known in LOCAL_BACKENDS:
        if backend == known:
            if address is not None and known != "ray":
                raise InputError(
                    f"--backend {backend} runs on this machine only; --address joins a Ray "
                    "cluster (leave out --backend, or give --backend ray)"
                )
            return known
    raise InputError(f"--backend must be one of {', '.join(LOCAL_BACKENDS)}, got {backend!r}")
