"""The IDfRA loop (paper §III): design → build with the robot → judge → replan, N times,
then select. A run lives in one directory (DESIGN §6, ``run_files``) and can be resumed
after the last complete iteration.
"""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

import numpy as np

from idfra.agents.base import Agents, BuildSummary, Context, IterationRecord
from idfra.blocks import BlockSet, load_blockset
from idfra.check import check_plan
from idfra.errors import IdfraError, InputError, LLMAnswerError
from idfra.geometry import resolve_heights
from idfra.lessons import LessonStore, observe
from idfra.pipeline.run_config import RunConfig, unchanged_streak
from idfra.pipeline.run_files import RunStore, StopReason, UsageTotals
from idfra.plan import AssemblyPlan, load_plan
from idfra.render import render_plan, save_png


class Builder(Protocol):
    def build(
        self, plan: AssemblyPlan, blockset: BlockSet, *, seed: int, out_dir: Path, gif: bool
    ) -> BuildSummary: ...


def iteration_seed(seed: int, index: int) -> int:
    """A spawn seed per iteration, derived from the run seed (DESIGN §7)."""
    return int(np.random.default_rng([seed, index]).integers(0, 2**31 - 1))


def iteration_label(index: int, total: int) -> str:
    """How the terminal names an iteration: its index, the one used in ``iterations/NN``,
    ``run.json`` and the report (0 is the initial design), and how far along the run is."""
    return f"iteration {index} ({index + 1} of {total})"


@dataclass
class Progress:
    """Where the loop reports what it is doing (stderr; silent under --json)."""

    say: Callable[[str], None] = lambda message: None


USAGE_FIELDS = ("calls", "input_tokens", "output_tokens", "images_sent", "cost_usd")


def usage_snapshot(agents: Agents) -> dict[str, float]:
    """The agents' model usage so far (zeros for agents that call no model)."""
    usage = agents.usage
    snapshot = usage() if callable(usage) else usage
    return {name: float(getattr(snapshot, name, 0) or 0) for name in USAGE_FIELDS}


def usage_of(agents: Agents) -> UsageTotals:
    """run.json's usage object."""
    snapshot = usage_snapshot(agents)
    return UsageTotals(
        calls=int(snapshot["calls"]),
        input_tokens=int(snapshot["input_tokens"]),
        output_tokens=int(snapshot["output_tokens"]),
        cost_usd=round(snapshot["cost_usd"], 6),
    )


class Loop:
    """One IDfRA run: the agents, the robot and the run directory.

    An agent whose answers stay invalid after the re-asks fails its iteration and the run
    goes on; a model server that cannot be reached (``LLMError``) stops the run, which
    can then be resumed.
    """

    def __init__(
        self,
        config: RunConfig,
        agents: Agents,
        builder: Builder,
        store: RunStore,
        progress: Progress | None = None,
        fallback_designer: Any = None,
        lessons: LessonStore | None = None,
    ) -> None:
        """Args:
        lessons: where each iteration's failure patterns are added (None: nowhere).
        """
        self.config = config
        self.lessons = lessons
        self.agents = agents
        self.builder = builder
        self.store = store
        self.progress = progress or Progress()
        self.fallback_designer = fallback_designer
        self.blockset = load_blockset(config.blockset)
        self.ctx = Context(
            target=config.target,
            blockset=self.blockset,
            work_dir=store.root,
            placement_error_mm=config.placement_error_mm,
        )
        self.timings: dict[str, float] = {"agents": 0.0, "build": 0.0, "render": 0.0}

    def run(self, records: list[IterationRecord] | None = None) -> dict[str, Any]:
        """Run (or continue) the loop; returns run.json's content."""
        history = list(records or [])
        self.store.save_config(self.config)
        patience = self.config.effective_patience
        stop = StopReason(
            reason=f"completed the {self.config.iterations} iterations asked for",
            iterations_run=self.config.iterations,
        )
        for index in range(len(history), self.config.iterations):
            if patience and unchanged_streak(history) >= patience:
                stop = StopReason(
                    reason=f"converged: {patience} iterations in a row changed nothing "
                    f"(--patience {patience})",
                    iterations_run=len(history),
                )
                self.progress.say(f"stopping early: {stop.reason}")
                break
            usage_before = usage_snapshot(self.agents)
            timings_before = dict(self.timings)
            started = time.perf_counter()
            self.store.start_iteration(index)
            record = self._iteration(index, history)
            usage_after = usage_snapshot(self.agents)
            record.extras["figures"] = {
                **{k: round(usage_after[k] - usage_before[k], 6) for k in USAGE_FIELDS},
                "seconds": {
                    **{k: round(self.timings[k] - timings_before[k], 3) for k in self.timings},
                    "total": round(time.perf_counter() - started, 3),
                },
            }
            history.append(record)
            self.store.save_iteration(record)
            self._learn(record)
            self._say_design(record)
            self.store.write_summary(self.config, history, None, usage_of(self.agents))
        self.progress.say("selecting the final design")
        selection = self._timed("agents", lambda: self.agents.selector.select(self.ctx, history))
        return self.store.write_summary(
            self.config, history, selection, usage_of(self.agents), stop
        )

    def _learn(self, record: IterationRecord) -> None:
        """Add the iteration's failure patterns to the lessons database."""
        if self.lessons is None:
            return
        build = record.build
        self.lessons.record(
            observe(
                record.plan,
                self.blockset,
                run=self.store.root.name,
                iteration=record.index,
                drifts_mm=[b.displacement_mm for b in record.check.blocks],
                outcomes=build.blocks if build is not None else (),
                events=[e.model_dump() for e in build.events] if build is not None else (),
            )
        )

    def _say_design(self, record: IterationRecord) -> None:
        """One line per iteration: the shape score and the move that led to this plan."""
        extra = record.feedback.model_extra if record.feedback is not None else None
        score = (extra or {}).get("shape_score")
        move = record.extras.get("move")
        if record.index == 0:
            how = "initial design"
        elif isinstance(move, dict):
            how = f"move: {move.get('label')}"
        else:
            how = "move: none (kept the plan)" if "move" in record.extras else ""
        shape = f"shape score {score:.3f}" if isinstance(score, int | float) else ""
        line = "; ".join(part for part in (shape, how) if part)
        if line:
            total = self.config.iterations
            self.progress.say(f"{iteration_label(record.index, total)}: {line}")

    def _timed(self, bucket: str, fn: Callable[[], Any]) -> Any:
        start = time.perf_counter()
        try:
            return fn()
        finally:
            self.timings[bucket] += time.perf_counter() - start

    def _next_plan(
        self, index: int, history: list[IterationRecord]
    ) -> tuple[AssemblyPlan, str | None]:
        if index == 0:
            if self.config.initial_plan:
                return load_plan(self.config.initial_plan), None
            try:
                return self._timed("agents", lambda: self.agents.designer.design(self.ctx)), None
            except LLMAnswerError as exc:
                if self.fallback_designer is None:
                    raise
                note = f"designer failed ({exc}); used the offline designer"
                self.progress.say(note)
                return self.fallback_designer.design(self.ctx), note
        try:
            plan = self._timed("agents", lambda: self.agents.replanner.replan(self.ctx, history))
            return plan, None
        except LLMAnswerError as exc:
            note = f"replanner failed ({exc}); kept the previous plan"
            self.progress.say(note)
            return history[-1].plan, note

    def _iteration(self, index: int, history: list[IterationRecord]) -> IterationRecord:
        total = self.config.iterations
        label = iteration_label(index, total)
        self.progress.say(f"{label}: planning")
        plan, failed = self._next_plan(index, history)
        plan = resolve_heights(plan)
        if plan.target is None:
            plan = plan.model_copy(update={"target": self.config.target})
        check = check_plan(plan, self.blockset, margins=True).report
        folder = self.store.iteration_dir(index)
        self.progress.say(f"{label}: building {len(plan.blocks)} blocks with the robot")
        build = self._timed(
            "build",
            lambda: self.builder.build(
                plan,
                self.blockset,
                seed=iteration_seed(self.config.seed, index),
                out_dir=folder,
                gif=self.config.gif,
            ),
        )
        render = folder / "render.png"
        self._timed("render", lambda: save_png(render_plan(plan, settle=True), render))
        record = IterationRecord(
            index=index, plan=plan, check=check, build=build, render=render, failed=failed
        )
        extras_for = getattr(self.agents.replanner, "extras_for", None)
        if index > 0 and callable(extras_for):
            record.extras.update(extras_for(index))  # e.g. the z snap's changes
        self.progress.say(
            f"{label}: built {build.blocks_correct}/{build.blocks_total} "
            f"correctly, missing {len(check.missing_blocks)}; judging"
        )
        try:
            record.feedback = self._timed(
                "agents", lambda: self.agents.judge.judge(self.ctx, record)
            )
        except LLMAnswerError as exc:
            record.failed = f"judge failed ({exc})"
            self.progress.say(record.failed)
        return record


def resume_records(store: RunStore) -> list[IterationRecord]:
    try:
        return store.load_iterations()
    except IdfraError:
        raise
    except Exception as exc:  # a damaged run directory is bad input, not a crash
        raise InputError(f"{store.root}: cannot resume ({exc})") from None
