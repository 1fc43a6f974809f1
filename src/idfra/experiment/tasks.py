"""One task per (method, target, run): an ordinary ``idfra run`` / ``idfra bloxnet`` directory.

`execute_task` is what a worker runs (in process or as a Ray task). It resumes a partial IDfRA
run after its last complete iteration; a partial Blox-Net run starts again, replaying the model
answers it already has from the run's answer cache, so no call is paid twice. It never raises:
a failure comes back as an outcome with its error, for the runner to retry or record.
"""

from __future__ import annotations

import os
import socket
import time
import traceback
import zlib
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal

import numpy as np

from idfra.experiment.limiter import RequestLimiter
from idfra.experiment.spec import ExperimentSpec, Method
from idfra.experiment.turns import TurnLimiter
from idfra.storage import slugify

if TYPE_CHECKING:
    from idfra.agents.llm.side_by_side import SideBySide

RUNS_DIR = "runs"
IDFRA_SUMMARY = "run.json"
BLOXNET_SUMMARY = "bloxnet.json"
TaskStatus = Literal["pending", "completed", "failed"]


@dataclass(frozen=True)
class Task:
    """What one worker builds: a method's run on one target."""

    method: Method
    target: str
    blocks: str
    run: int
    seed: int

    @property
    def key(self) -> str:
        return f"{self.method}/{slugify(self.target)}/{self.run}"

    def run_dir(self, root: Path) -> Path:
        """``DIR/runs/<method>/<target-slug>/<run>/``."""
        return Path(root) / RUNS_DIR / self.method / slugify(self.target) / str(self.run)


def task_seed(seed: int, target: str, run: int) -> int:
    """The seed of a (target, run), from the spec's seed; both methods share it."""
    stream = [seed, zlib.crc32(slugify(target).encode("utf-8")), run]
    return int(np.random.default_rng(stream).integers(0, 2**31 - 1))


def plan_tasks(spec: ExperimentSpec) -> list[Task]:
    """Every task, in order: method, then target, then run."""
    return [
        Task(
            method=method,
            target=entry.target,
            blocks=entry.blocks,
            run=run,
            seed=task_seed(spec.seed, entry.target, run),
        )
        for method in spec.methods
        for entry in spec.target_entries()
        for run in range(spec.runs)
    ]


def is_complete(task: Task, root: Path) -> bool:
    """Whether the task's run directory holds a finished run (its summary and final plan)."""
    from idfra.baseline.run_files import BloxNetStore
    from idfra.errors import InputError
    from idfra.pipeline.run_files import RunStore

    folder = task.run_dir(root)
    try:
        if task.method == "idfra":
            store = RunStore(folder)
            summary = store.read_summary()
            chosen = None if summary is None else summary.selected_iteration
            files = store.files
        else:
            blox = BloxNetStore(folder)
            bsummary = blox.read_summary()
            chosen = None if bsummary is None else bsummary.selected_candidate
            files = blox.files
    except InputError:
        return False
    return chosen is not None and files.find("final_plan.json") is not None


@dataclass(frozen=True)
class TaskSettings:
    """What a worker needs from the spec (picklable; never a secret)."""

    agent: str
    model: str
    base_url: str | None
    iterations: int
    gif: bool
    candidates: int
    corrections: int

    @classmethod
    def of(cls, spec: ExperimentSpec) -> TaskSettings:
        return cls(
            agent=spec.agent,
            model=spec.model,
            base_url=spec.base_url,
            iterations=spec.idfra.iterations,
            gif=spec.idfra.gif,
            candidates=spec.bloxnet.candidates,
            corrections=spec.bloxnet.corrections,
        )


@dataclass(frozen=True)
class TaskOutcome:
    """How one attempt at a task ended."""

    status: TaskStatus
    seconds: float
    host: str
    pid: int
    cost_usd: float
    error: str | None = None
    max_rss_mb: float | None = None  # the worker process's peak resident memory so far
    node_id: str | None = None  # the Ray node it ran on (None: no Ray)


def execute_task(
    task: Task, settings: TaskSettings, root: Path, limiter: RequestLimiter | None
) -> TaskOutcome:
    """Run (or finish) one task into its run directory; never raises."""
    started = time.perf_counter()
    folder = task.run_dir(root)
    error = None
    try:
        if is_complete(task, root):
            pass
        elif task.method == "idfra":
            _run_idfra(task, settings, folder, limiter)
        else:
            _run_bloxnet(task, settings, folder, limiter)
    except Exception as exc:  # a failed task is recorded and retried, the experiment goes on
        error = f"{type(exc).__name__}: {exc}".strip()
        if not isinstance(exc, _EXPECTED_ERRORS):
            error += f" | {_raised_at(exc)}"
    return TaskOutcome(
        status="completed" if error is None and is_complete(task, root) else "failed",
        seconds=round(time.perf_counter() - started, 3),
        host=socket.gethostname(),
        pid=os.getpid(),
        cost_usd=run_cost_usd(folder),
        error=error or (None if is_complete(task, root) else "the run left no final plan"),
        max_rss_mb=peak_rss_mb(),
    )


def _raised_at(exc: BaseException) -> str:
    """Where a caught error was raised: ``at FILE:LINE in FUNCTION`` (its innermost frame)."""
    last = traceback.extract_tb(exc.__traceback__)[-1]
    return f"at {Path(last.filename).name}:{last.lineno} in {last.name}"


def peak_rss_mb() -> float:
    """This process's peak resident memory (Linux reports KiB)."""
    import resource

    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024.0, 1)


def run_cost_usd(folder: Path) -> float:
    """What the run's model calls cost, over every session of it (cache replays are free)."""
    from idfra.llm import read_transcript

    if not (folder / "llm").is_dir():
        return 0.0
    try:
        entries = read_transcript(folder)
    except Exception:  # an unreadable transcript costs nothing we can tell
        return 0.0
    return round(
        sum(
            float((e.get("usage") or {}).get("cost_usd") or 0.0)
            for e in entries
            if not e.get("cached")
        ),
        6,
    )


def _client(settings: TaskSettings, folder: Path, limiter: RequestLimiter | None) -> Any:
    from idfra.agents.factory import ModelSettings, llm_client

    model = ModelSettings.layered(
        command_line={"model": settings.model, "base_url": settings.base_url}
    )
    return llm_client(
        model, folder, needs='agent = "llm"', request_slot=limiter.slot if limiter else None
    )


def _run_idfra(
    task: Task, settings: TaskSettings, folder: Path, limiter: RequestLimiter | None
) -> None:
    from idfra.agents.factory import build_agents
    from idfra.agents.offline import offline_agents
    from idfra.pipeline import Loop, RobotBuilder, RunConfig, RunStore, resume_records

    store = RunStore(folder)
    if (folder / "config.json").is_file():
        config = store.load_config().model_copy(update={"iterations": settings.iterations})
        records = resume_records(store)
    else:
        config = RunConfig(
            target=task.target,
            blockset=task.blocks,
            iterations=settings.iterations,
            agent=settings.agent,
            model=settings.model if settings.agent == "llm" else None,
            base_url=settings.base_url if settings.agent == "llm" else None,
            seed=task.seed,
            gif=settings.gif,
        )
        records = []
    agents = build_agents(
        config,
        folder,
        request_slot=limiter.slot if limiter else None,
        side_by_side=_side_by_side(limiter),
    )
    fallback = offline_agents(seed=config.seed).designer if config.agent == "llm" else None
    Loop(config, agents, RobotBuilder(), store, fallback_designer=fallback).run(records)


def _side_by_side(limiter: RequestLimiter | None) -> SideBySide:
    """A task's independent asks at once, its thread waiting out of its turn meanwhile."""
    from idfra.agents.llm.side_by_side import SideBySide
    from idfra.config import LLM_ASKS_AT_ONCE

    if isinstance(limiter, TurnLimiter):
        return SideBySide(LLM_ASKS_AT_ONCE, waiting=limiter.turn.waiting)
    return SideBySide(LLM_ASKS_AT_ONCE)


def _run_bloxnet(
    task: Task, settings: TaskSettings, folder: Path, limiter: RequestLimiter | None
) -> None:
    from idfra.agents.base import Context
    from idfra.baseline import BloxNet, LLMCorrector, LLMRater, OfflineCorrector
    from idfra.blocks import load_blockset

    ctx = Context(target=task.target, blockset=load_blockset(task.blocks), work_dir=folder)
    client = None
    if settings.agent == "llm":
        from idfra.agents.llm import LLMDesigner
        from idfra.baseline.bloxnet import SampleTagged

        client = _client(settings, folder, limiter)
        llm = client
        run = BloxNet(
            ctx,
            designer_for=lambda k: LLMDesigner(SampleTagged(llm, f"candidate-{k}")),  # type: ignore[arg-type]
            corrector=LLMCorrector(llm),
            rater=LLMRater(llm),
            root=folder,
        )
    else:
        from idfra.agents.offline import OfflineDesigner

        run = BloxNet(
            ctx,
            designer_for=lambda k: OfflineDesigner(seed=task.seed + k),
            corrector=OfflineCorrector(),
            rater=None,
            root=folder,
        )
    # an LLM run waits on answers: its candidates are asked for at once (the limiter bounds it)
    parallel = settings.candidates if settings.agent == "llm" else 1
    if isinstance(limiter, TurnLimiter) and parallel > 1:
        # the candidates' threads compute in the task's turn; this one only waits for them
        with limiter.turn.waiting():
            results, selected, reason = run.run(
                settings.candidates,
                settings.corrections,
                parallel=parallel,
                candidate_thread=limiter.turn.computing,
            )
    else:
        results, selected, reason = run.run(
            settings.candidates, settings.corrections, parallel=parallel
        )
    run.write_summary(
        results,
        selected,
        reason,
        blockset=task.blocks,
        agent=settings.agent,
        model=client.model if client else None,
        seed=task.seed,
        corrections=settings.corrections,
        usage=client.usage.model_dump(mode="json") if client else None,
    )


def _expected() -> tuple[type[Exception], ...]:
    from idfra.errors import IdfraError

    return (IdfraError,)


_EXPECTED_ERRORS = _expected()
