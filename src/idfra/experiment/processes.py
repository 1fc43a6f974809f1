"""Local worker processes: the backend of ``--workers K`` on this machine (no Ray).

The driver first imports what a task needs (`TASK_MODULES`), then forks K worker processes
(multiprocessing's "fork" context): they inherit those imports instead of paying them again,
and nothing else runs beside them. Each worker runs the tasks it is handed in threads: one at
a time offline (an offline task computes all the time), `runner_threads` at once with
``agent = "llm"`` (a task mostly waits for answers; the request limiter, lock files shared by
every process of this host, is the only bound on requests in flight and shares a 429's
Retry-After pause); those threads take turns at the CPU, oldest task first (`ComputeTurn`: a
task holds it while it computes, not while it waits for an answer), and their requests wait
for a slot in the same order across processes (`FileSlots.ranked`). A task goes to the least
busy worker.

Each worker has its own pipe: tasks go down it, outcomes come back up it (a worker killed in
the middle of a message leaves no lock held that another worker needs). A worker that dies
turns its tasks in flight into failed attempts ("worker lost", for the runner to retry) and is
replaced by a new fork, `RUNNER_REPLACEMENTS` times in all; after that its place is dropped,
and once no worker is left every task fails at once. A worker dies with its driver (the
kernel's parent-death signal, and a check of its parent in its loop), ignores Ctrl-C (the
driver's interrupt stops it through `close`), and `close` ends every worker, bounded: told to
stop, then SIGTERM, then SIGKILL.
"""

from __future__ import annotations

import contextlib
import ctypes
import importlib
import itertools
import multiprocessing
import os
import signal
import socket
import sys
import threading
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from multiprocessing.connection import Connection, wait
from multiprocessing.process import BaseProcess
from pathlib import Path
from typing import Any

from idfra.experiment.backends import (
    RUNNER_REPLACEMENTS,
    SLOTS_DIR,
    Submission,
    runner_threads,
)
from idfra.experiment.limiter import FileSlots, RequestLimiter
from idfra.experiment.tasks import Task, TaskOutcome, TaskSettings, execute_task, run_cost_usd
from idfra.experiment.turns import ComputeTurn, TaskTurn, task_limiter

# what a task imports (the runs, both methods, the robot, the model client), imported by the
# driver before it forks so that no worker imports them again
TASK_MODULES = (
    "idfra.pipeline",
    "idfra.pipeline.run_files",
    "idfra.baseline",
    "idfra.baseline.run_files",
    "idfra.agents.factory",
    "idfra.agents.offline",
    "idfra.sim.executor",
    "idfra.evaluation.distractors",
)
LLM_TASK_MODULES = ("idfra.agents.llm", "idfra.baseline.bloxnet", "idfra.llm", "openai")
PARENT_CHECK_S = 0.5  # a worker looks this often whether its driver is still alive
STOP_WAIT_S = 5.0  # close(): how long idle workers, told to stop, may take to end
TERMINATE_WAIT_S = 5.0  # close(): how long after SIGTERM before SIGKILL
KILL_WAIT_S = 5.0  # close(): how long after SIGKILL (a process in the kernel ends late)
PR_SET_PDEATHSIG = 1  # prctl(2): the signal a process gets when its parent dies
DRIVER_GONE_EXIT = 3  # a worker's exit code when its driver died


@dataclass(eq=False)  # a worker is itself: compared by identity
class _Worker:
    process: BaseProcess
    conn: Connection  # the driver's end of the worker's pipe
    running: dict[int, Submission] = field(default_factory=dict)  # by ticket

    @property
    def pid(self) -> int:
        return self.process.pid or 0


class ProcessBackend:
    """``workers`` worker processes forked from this one, each running tasks in threads.

    Args:
        workers: worker processes (at least 1).
        replacements: how many dead workers are replaced by new ones, in all.
    """

    def __init__(
        self,
        settings: TaskSettings,
        root: Path,
        max_requests: int,
        *,
        workers: int,
        replacements: int = RUNNER_REPLACEMENTS,
    ) -> None:
        self.settings = settings
        self.root = Path(root)
        self.limiter: RequestLimiter = FileSlots(self.root / SLOTS_DIR, max_requests)
        self.started_s = 0.0  # no Ray to start (the runner names only Ray's start)
        self.replaced = 0  # dead workers replaced so far
        self._replacements = replacements
        self._threads = runner_threads(workers, max_requests) if settings.agent == "llm" else 1
        self._context = multiprocessing.get_context("fork")
        self._tickets = itertools.count()
        self._ready: list[tuple[Submission, TaskOutcome]] = []
        self._workers: list[_Worker | None] = []
        preload(settings.agent)
        for _ in range(workers):
            self._workers.append(self._start_worker())

    def pids(self) -> list[int]:
        """The live workers' process ids, in worker order."""
        return [w.pid for w in self._live()]

    def _live(self) -> list[_Worker]:
        return [w for w in self._workers if w is not None]

    def _start_worker(self) -> _Worker:
        ours, theirs = self._context.Pipe(duplex=True)
        # the worker closes its copies of the driver's ends (of its own pipe and the others')
        others = [ours, *(w.conn for w in self._live())]
        process = self._context.Process(
            target=_worker_main,
            args=(theirs, others, self._threads, self.settings, self.root, self.limiter),
            kwargs={"parent": os.getpid()},
            name="idfra-experiment-worker",
            daemon=True,
        )
        process.start()
        theirs.close()  # the worker holds its end alone: its death is an end of file here
        return _Worker(process, ours)

    def submit(self, submission: Submission) -> None:
        live = self._live()
        if not live:
            error = f"no worker process left ({self.replaced} replaced, all lost)"
            self._ready.append((submission, self._lost_outcome(submission, 0, error)))
            return
        worker = min(live, key=lambda w: len(w.running))
        ticket = next(self._tickets)
        worker.running[ticket] = submission
        # a worker that just died takes it as lost: next_finished sees the death
        with contextlib.suppress(OSError):
            worker.conn.send((ticket, submission.task))

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        while not self._ready:
            live = self._live()
            if not live:
                raise RuntimeError("next_finished: no task in flight and no worker left")
            waiting: dict[Any, _Worker] = {w.conn: w for w in live}
            waiting.update({w.process.sentinel: w for w in live})
            for ready in wait(list(waiting)):
                worker = waiting[ready]
                if worker not in self._workers:  # its pipe and its death in one round
                    continue
                if ready is worker.conn:
                    self._receive(worker)
                else:
                    self._lost(worker)
        return self._ready.pop(0)

    def _receive(self, worker: _Worker) -> None:
        try:
            ticket, outcome = worker.conn.recv()
        except (EOFError, OSError):  # it ended (or died mid-message)
            self._lost(worker)
            return
        self._ready.append((worker.running.pop(ticket), outcome))

    def _lost(self, worker: _Worker) -> None:
        """A worker ended: keep what it sent, fail its tasks in flight, replace it."""
        with contextlib.suppress(EOFError, OSError):
            while worker.conn.poll(0):
                ticket, outcome = worker.conn.recv()
                self._ready.append((worker.running.pop(ticket), outcome))
        _stop([worker.process], wait_s=0.0)  # its pipe ended: it is gone, or made to go
        pid, how = worker.pid, _exit_reason(worker.process.exitcode)
        for submission in worker.running.values():
            error = f"worker lost: process {pid} ended ({how})"
            self._ready.append((submission, self._lost_outcome(submission, pid, error)))
        worker.running.clear()
        worker.conn.close()
        if worker.process.exitcode is not None:
            worker.process.close()  # its sentinel and pipe
        index = self._workers.index(worker)
        if self.replaced < self._replacements:
            self.replaced += 1
            self._workers[index] = self._start_worker()
        else:
            self._workers[index] = None

    def _lost_outcome(self, submission: Submission, pid: int, error: str) -> TaskOutcome:
        folder = submission.task.run_dir(self.root)
        return TaskOutcome(
            status="failed",
            seconds=0.0,
            host=socket.gethostname(),
            pid=pid,
            cost_usd=run_cost_usd(folder),  # what the lost attempt paid is in the transcript
            error=error,
        )

    def pending(self) -> int:
        return len(self._ready) + sum(len(w.running) for w in self._live())

    def capacity(self) -> int:
        """Tasks the live workers run at once (at least one: with none left, tasks fail)."""
        return max(1, len(self._live()) * self._threads)

    def close(self) -> None:
        """Stop every worker, bounded: idle ones are told to, then SIGTERM, then SIGKILL."""
        workers = self._live()
        busy = any(w.running for w in workers)
        for worker in workers:
            with contextlib.suppress(OSError):
                worker.conn.send(None)
        _stop([w.process for w in workers], wait_s=0.0 if busy else STOP_WAIT_S)
        for worker in workers:
            worker.conn.close()
        self._workers = []
        self._ready.clear()


def preload(agent: str) -> None:
    """Import what a task of ``agent`` needs, so that forked workers inherit it."""
    for name in (*TASK_MODULES, *(LLM_TASK_MODULES if agent == "llm" else ())):
        importlib.import_module(name)


def _stop(processes: list[BaseProcess], *, wait_s: float) -> None:
    """End ``processes``: wait ``wait_s`` for them, then SIGTERM, then SIGKILL (bounded)."""
    for step, grace in ((None, wait_s), ("terminate", TERMINATE_WAIT_S), ("kill", KILL_WAIT_S)):
        alive = [p for p in processes if p.exitcode is None]
        if not alive:
            return
        if step is not None:
            for process in alive:
                with contextlib.suppress(OSError):
                    getattr(process, step)()
        deadline = time.monotonic() + grace
        for process in alive:
            process.join(timeout=max(0.0, deadline - time.monotonic()))


def _exit_reason(code: int | None) -> str:
    if code is None:
        return "still running"
    if code < 0:
        return f"killed by {signal.Signals(-code).name}"
    return f"exit code {code}"


def _worker_main(
    conn: Connection,
    others: list[Connection],
    threads: int,
    settings: TaskSettings,
    root: Path,
    limiter: RequestLimiter,
    *,
    parent: int,
) -> None:
    """A worker's life: run each task it is sent in a thread, send back its outcome."""
    _die_with_parent(parent)
    for other in others:  # copies of the driver's ends of the pipes
        other.close()
    signal.signal(signal.SIGINT, signal.SIG_IGN)  # Ctrl-C reaches the driver, which stops us
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    # fresh stdout/stderr: a thread of the driver may have held their locks at the fork
    sys.stdout = open(1, "w", closefd=False, buffering=1)  # noqa: SIM115
    sys.stderr = open(2, "w", closefd=False, buffering=1)  # noqa: SIM115
    sending = threading.Lock()
    turn = ComputeTurn() if threads > 1 else None  # tasks side by side compute oldest first

    def run(ticket: int, task: Task) -> None:
        try:
            if turn is None:
                outcome = execute_task(task, settings, root, limiter)
            else:
                task_turn = TaskTurn(turn, ticket)
                with task_turn.computing():
                    outcome = execute_task(task, settings, root, task_limiter(limiter, task_turn))
        except BaseException as exc:  # execute_task never raises; an interpreter error may
            outcome = TaskOutcome("failed", 0.0, socket.gethostname(), os.getpid(), 0.0,
                                  f"{type(exc).__name__}: {exc}")  # fmt: skip
        with sending:
            conn.send((ticket, outcome))

    with ThreadPoolExecutor(max_workers=threads, thread_name_prefix="task") as pool:
        while True:
            if os.getppid() != parent:
                os._exit(DRIVER_GONE_EXIT)
            try:
                if not conn.poll(PARENT_CHECK_S):
                    continue
                message = conn.recv()
            except (EOFError, OSError):  # the driver closed its end
                os._exit(DRIVER_GONE_EXIT)
            if message is None:
                return
            pool.submit(run, *message)


def _die_with_parent(parent: int) -> None:
    """Have the kernel kill this process when its parent dies (Linux), and check it has not
    died already."""
    if sys.platform.startswith("linux"):
        with contextlib.suppress(OSError, AttributeError):
            ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGKILL)
    if os.getppid() != parent:
        os._exit(DRIVER_GONE_EXIT)
