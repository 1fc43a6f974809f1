"""Where tasks run: in this process (``--workers 1``); on this machine in K worker processes
forked from the driver (``--workers K``, `idfra.experiment.processes`, the default) or on a local
Ray with K CPUs (``--backend ray``); or on an existing Ray cluster (``--address
auto|HOST:PORT|ray://HOST:10001``, always Ray).

A backend takes task submissions and hands back outcomes in the order they finish; its
``capacity()`` is how many tasks it runs at once. An offline task takes one CPU. A task of
``agent = "llm"`` mostly waits for answers, so as many run at once as
``max_concurrent_requests`` (or as CPUs, if more), and the request limiter is the only bound on
the requests in flight: on this machine as threads of one worker process per CPU (forked
workers, or one `TaskRunner` actor per CPU on a local Ray: a process, and its imports, per CPU
rather than per task); on a joined cluster, whose nodes come and go, as Ray tasks of a
fraction of a CPU each.
"""

from __future__ import annotations

import dataclasses
import itertools
import logging
import math
import os
import time
from collections import Counter
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal, Protocol

from idfra.errors import ConfigError
from idfra.experiment.limiter import ActorSlots, FileSlots, RequestLimiter, SlotCounter
from idfra.experiment.tasks import Task, TaskOutcome, TaskSettings, execute_task
from idfra.experiment.turns import ComputeTurn, TaskTurn, task_limiter

RAY_BIND_ADDRESS = "127.0.0.1"  # a local Ray listens on loopback only
# Ray's single-machine switch: with it off, Ray takes the loopback address as the node's and
# binds every server to it (else it swaps 127.0.0.1 for the host's address and listens on all)
RAY_SINGLE_MACHINE_ENV = "RAY_ENABLE_WINDOWS_OR_OSX_CLUSTER"
SLOTS_DIR = ".request-slots"
OFFLINE_TASK_CPUS = 1.0  # an offline task computes all the time
RAY_RESOURCE_UNITS = 10_000  # Ray counts fractional resources in 1/10000ths
LOOPBACK_HOSTS = ("127.0.0.1", "localhost", "::1", "[::1]")
RAY_HEAD_RESOURCE = "node:__internal_head__"  # the resource Ray gives the head node alone
# a local Ray starts no idle workers ahead of the tasks (each imports Ray: CPU a LLM run's
# TaskRunner actors, which get worker processes of their own, would never use)
NO_PRESTART = {"prestart_worker_first_driver": False, "enable_worker_prestart": False}
# TaskRunners whose process died are replaced by new ones this often in all, then not (their
# tasks go to the others, or to Ray tasks once none is left)
RUNNER_REPLACEMENTS = 3
# TaskRunner tasks in flight per request slot: a task computes between its answers (checks,
# simulation, renders: about a third of its time), and meanwhile another's request keeps the
# slot busy; with two, both often compute at once and the slot idles
LLM_TASKS_PER_SLOT = 3
LocalBackend = Literal["processes", "ray"]  # what runs ``--workers K`` without ``--address``
LOCAL_BACKENDS: tuple[LocalBackend, ...] = ("processes", "ray")


@dataclass(frozen=True)
class Submission:
    task: Task
    attempt: int


class Backend(Protocol):
    limiter: RequestLimiter
    started_s: float  # how long the backend took to start (Ray), 0 in process

    def submit(self, submission: Submission) -> None: ...

    def next_finished(self) -> tuple[Submission, TaskOutcome]: ...

    def pending(self) -> int: ...

    def capacity(self) -> int: ...

    def close(self) -> None: ...


class InProcessBackend:
    """Runs each task when asked for the next outcome: one at a time, no Ray (debugging)."""

    def __init__(self, settings: TaskSettings, root: Path, max_requests: int) -> None:
        self.settings = settings
        self.root = root
        self.limiter: RequestLimiter = FileSlots(root / SLOTS_DIR, max_requests)
        self._queue: list[Submission] = []
        self.started_s = 0.0

    def submit(self, submission: Submission) -> None:
        self._queue.append(submission)

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        submission = self._queue.pop(0)
        return submission, execute_task(submission.task, self.settings, self.root, self.limiter)

    def pending(self) -> int:
        return len(self._queue)

    def capacity(self) -> int:
        return 1

    def close(self) -> None:
        self._queue.clear()


class RayBackend:
    """Ray tasks, one CPU each (a fraction for LLM tasks). Starts (and stops) a local Ray, or
    joins a cluster.

    Args:
        workers: CPUs of the local Ray (ignored with ``address``).
        address: "auto" (RAY_ADDRESS, else the cluster started last on this machine),
            "HOST:PORT" or "ray://host:10001" to join a running cluster.
    """

    def __init__(
        self,
        settings: TaskSettings,
        root: Path,
        max_requests: int,
        *,
        workers: int,
        address: str | None,
    ) -> None:
        if address is None or _on_this_machine(address):
            _single_machine_ray()
        try:
            import ray
        except ImportError:
            raise ConfigError("--workers > 1 and --address need the ray package") from None
        self.settings = settings
        self.root = root
        self.started_s = 0.0
        started = time.perf_counter()
        self._owns_cluster = address is None
        try:
            if address is None:
                ray.init(
                    address="local",  # a Ray of its own, whatever RAY_ADDRESS or other Rays say
                    num_cpus=workers,
                    include_dashboard=False,
                    logging_level=logging.ERROR,
                    log_to_driver=False,
                    _node_ip_address=RAY_BIND_ADDRESS,
                    configure_logging=True,
                    _system_config=NO_PRESTART,
                )
            else:
                ray.init(address=address, logging_level=logging.ERROR, log_to_driver=False)
        except (ConnectionError, ValueError, RuntimeError) as exc:
            where = address or "a local Ray"
            raise ConfigError(f"--address: cannot start or join {where} ({exc})") from None
        self.started_s = time.perf_counter() - started
        if address is None:
            self.limiter: RequestLimiter = FileSlots(root / SLOTS_DIR, max_requests)
        else:  # workers on other hosts share no disk: an actor counts the slots
            self.limiter = cluster_limiter(max_requests)
        cpus = float(ray.cluster_resources().get("CPU", 0.0)) if address else float(workers)
        self.task_cpus = task_cpus(settings.agent, cpus, max_requests)
        self._cpus = cpus
        self._remote: Any = ray.remote(num_cpus=self.task_cpus, max_retries=0)(_ray_task)
        self._running: dict[Any, Submission] = {}
        # TaskRunner actors (a local Ray's LLM tasks; None: died and not replaced)
        self._runners: list[Any | None] = []
        self._runner_of: dict[Any, tuple[int, Any]] = {}  # each running task's runner
        self._replaced = 0
        self._submitted = itertools.count()  # the lock files' queue: older submissions first
        self._threads = 1
        if self._owns_cluster and settings.agent == "llm":
            count = max(1, int(cpus))
            self._threads = runner_threads(count, max_requests)
            self._runner_class: Any = ray.remote(TaskRunner).options(
                num_cpus=OFFLINE_TASK_CPUS,
                max_concurrency=self._threads,
                # a new actor replaces one that died (`_runner_lost`): calls to a new actor
                # wait for it to start, calls to a restarting one would fail at once
                max_restarts=0,
                max_task_retries=0,
            )
            self._runners = [self._runner_class.remote() for _ in range(count)]

    def submit(self, submission: Submission) -> None:
        order = next(self._submitted)
        limiter = self._limiter_for(submission, order)
        args = (submission.task, self.settings, str(self.root), limiter)
        live = [i for i, runner in enumerate(self._runners) if runner is not None]
        if live:  # the least busy runner
            busy = Counter(index for index, _ in self._runner_of.values())
            index = min(live, key=busy.__getitem__)
            runner: Any = self._runners[index]
            ref = runner.run.remote(*args, order)
            self._runner_of[ref] = (index, runner)
        else:
            ref = self._remote.remote(*args)
        self._running[ref] = submission

    def _runner_lost(self, index: int, runner: Any) -> None:
        """Replace a TaskRunner whose process died (once, whichever of its calls tells)."""
        import ray

        current = self._runners[index]
        if current is None or current is not runner:
            return
        ray.kill(current, no_restart=True)
        if self._replaced < RUNNER_REPLACEMENTS:
            self._replaced += 1
            self._runners[index] = self._runner_class.remote()
        else:
            self._runners[index] = None

    def _limiter_for(self, submission: Submission, order: int) -> RequestLimiter:
        """The limiter of the ``order``-th submission, its calls waiting in the order of
        submission (older first); the actor's slots also know it by its attempt."""
        if isinstance(self.limiter, ActorSlots):
            return dataclasses.replace(self.limiter, holder=_holder(submission), priority=order)
        if isinstance(self.limiter, FileSlots):
            return self.limiter.ranked(order)
        return self.limiter

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        import ray

        done, _ = ray.wait(list(self._running), num_returns=1)
        ref = done[0]
        submission = self._running.pop(ref)
        ran_on = self._runner_of.pop(ref, None)
        try:
            outcome: TaskOutcome = ray.get(ref)
        except Exception as exc:  # the worker died (killed, out of memory): a failed attempt
            if ran_on is not None:
                self._runner_lost(*ran_on)
            if isinstance(self.limiter, ActorSlots):  # it may have died holding slots
                self.limiter.actor.release_holder.remote(_holder(submission))
            outcome = TaskOutcome(
                status="failed",
                node_id=None,
                seconds=0.0,
                host="?",
                pid=0,
                cost_usd=0.0,
                error=f"worker lost: {type(exc).__name__}: {str(exc).splitlines()[0][:300]}",
            )
        return submission, outcome

    def pending(self) -> int:
        return len(self._running)

    def capacity(self) -> int:
        """Tasks that fit the cluster's CPUs now (nodes come and go), at least one."""
        import ray

        live = sum(runner is not None for runner in self._runners)
        if live:
            return live * self._threads

        cpus = (
            float(ray.cluster_resources().get("CPU", 0.0)) if not self._owns_cluster else self._cpus
        )
        return max(1, int(cpus / self.task_cpus + 1e-9))

    def close(self) -> None:
        import ray

        for runner in self._runners:  # an actor's calls cannot be force-cancelled: kill it
            if runner is not None:
                ray.kill(runner, no_restart=True)
        for ref in self._running:
            if ref not in self._runner_of:
                ray.cancel(ref, force=True)
        self._running.clear()
        self._runner_of.clear()
        ray.shutdown()


def cluster_limiter(max_requests: int) -> ActorSlots:
    """The request limiter of a joined cluster: a `SlotCounter` actor on the head node.

    The head holds the cluster's own state, so a worker node lost in the middle of a request
    cannot take the count with it. The placement is hard: Ray's soft node affinity places an
    actor of no resources on any node.
    """
    import ray
    from ray.util.scheduling_strategies import NodeAffinitySchedulingStrategy

    nodes: list[dict[str, Any]] = ray.nodes()  # type: ignore[no-untyped-call]
    node = limiter_node(nodes, ray.get_runtime_context().get_node_id())
    actor: Any = ray.remote(num_cpus=0)(SlotCounter)
    on_node = NodeAffinitySchedulingStrategy(node, soft=False)
    return ActorSlots(actor.options(scheduling_strategy=on_node).remote(max_requests))


def limiter_node(nodes: list[dict[str, Any]], driver_node: str) -> str:
    """The live head node of ``nodes`` (``ray.nodes()``), else the driver's own node (a driver
    outlives no node it runs on)."""
    for node in nodes:
        if node.get("Alive") and RAY_HEAD_RESOURCE in node.get("Resources", {}):
            return str(node["NodeID"])
    return driver_node


def _holder(submission: Submission) -> str:
    return f"{submission.task.key}#{submission.attempt}"


def task_cpus(agent: str, cpus: float, max_requests: int) -> float:
    """The CPUs one task asks Ray for: one offline; an LLM task a share small enough that
    ``max_requests`` tasks (or one per CPU, if more) run at once."""
    if agent != "llm" or cpus <= 0:
        return OFFLINE_TASK_CPUS
    share = math.floor(RAY_RESOURCE_UNITS * cpus / max(max_requests, cpus)) / RAY_RESOURCE_UNITS
    return min(OFFLINE_TASK_CPUS, max(share, 1 / RAY_RESOURCE_UNITS))


def runner_threads(runners: int, max_requests: int) -> int:
    """The tasks each of ``runners`` TaskRunners runs at once: `LLM_TASKS_PER_SLOT` per request
    slot (or per runner, if there are more runners than slots), shared out."""
    return math.ceil(LLM_TASKS_PER_SLOT * max(max_requests, runners) / runners)


def _on_this_machine(address: str) -> bool:
    """Whether ``--address`` (or RAY_ADDRESS, for "auto") names a cluster on loopback."""
    if address == "auto":
        address = os.environ.get("RAY_ADDRESS", "")
    host = address.removeprefix("ray://").rsplit(":", 1)[0]
    return host in LOOPBACK_HOSTS


def _single_machine_ray() -> None:
    """Keep a local Ray on loopback (set before Ray reads its constants, and after)."""
    import sys

    os.environ[RAY_SINGLE_MACHINE_ENV] = "0"
    constants = sys.modules.get("ray._private.ray_constants")
    if constants is not None:
        constants.ENABLE_RAY_CLUSTER = False  # type: ignore[attr-defined]


class TaskRunner:
    """A Ray actor of one CPU that runs the tasks it is given in threads, each as `_ray_task`
    would (an LLM task mostly waits for answers; the limiter bounds its requests). Its tasks
    take turns at its CPU oldest first, as a worker process's do (`turns.ComputeTurn`)."""

    def __init__(self) -> None:
        self._turn = ComputeTurn()

    def run(
        self, task: Task, settings: TaskSettings, root: str, limiter: RequestLimiter, ticket: int
    ) -> Any:
        turn = TaskTurn(self._turn, ticket)
        with turn.computing():
            return _ray_task(task, settings, root, task_limiter(limiter, turn))


def _ray_task(
    task: Task, settings: TaskSettings, root: str, limiter: RequestLimiter
) -> TaskOutcome:
    import ray

    os.environ.setdefault("PYTHONHASHSEED", "0")
    outcome = execute_task(task, settings, Path(root), limiter)
    return dataclasses.replace(outcome, node_id=ray.get_runtime_context().get_node_id())


def open_backend(
    settings: TaskSettings,
    root: Path,
    max_requests: int,
    *,
    workers: int,
    address: str | None,
    local: LocalBackend = "processes",
) -> Backend:
    """In process for one worker and no address; K worker processes (``local = "processes"``)
    or a local Ray (``"ray"``) for K workers; Ray for an address."""
    if workers < 1:
        raise ConfigError(f"--workers must be at least 1, got {workers}")
    if local not in LOCAL_BACKENDS:
        raise ConfigError(f"--backend must be one of {', '.join(LOCAL_BACKENDS)}, got {local!r}")
    if workers == 1 and address is None:
        return InProcessBackend(settings, root, max_requests)
    if address is None and local == "processes":
        from idfra.experiment.processes import ProcessBackend

        return ProcessBackend(settings, root, max_requests, workers=workers)
    return RayBackend(settings, root, max_requests, workers=workers, address=address)
