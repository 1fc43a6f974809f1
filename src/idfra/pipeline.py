"""The IDfRA loop (paper §III): design → build with the robot → judge → replan, N times,
then select. A run lives in one directory (DESIGN §6) and can be resumed after the last
complete iteration.
"""

from __future__ import annotations

import time
import warnings
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol, TypeVar

import numpy as np
from pydantic import BaseModel, ValidationError, field_validator

from idfra.agents.base import Agents, BuildSummary, Context, Feedback, IterationRecord, Selection
from idfra.blocks import BlockSet, load_blockset
from idfra.check import CheckReport, check_plan
from idfra.config import DEFAULT_ITERATIONS, JUDGE_MAX_KEYFRAMES, LLM_IMAGE_DETAIL, ImageDetail
from idfra.errors import IdfraError, InputError, LLMAnswerError
from idfra.geometry import resolve_heights
from idfra.jsonfile import read_json_file
from idfra.llm.secrets import redact_url
from idfra.plan import AssemblyPlan, load_plan, parse_plan
from idfra.render import render_plan, save_png
from idfra.robot_builder import load_build
from idfra.storage import clear_dir, write_json_atomic

COMPLETE_MARKER = "iteration.json"


class RunConfig(BaseModel):
    """Everything that defines a run (saved in config.json; never a secret)."""

    target: str
    blockset: str  # the name or path the user gave
    iterations: int = DEFAULT_ITERATIONS
    agent: str = "offline"
    model: str | None = None
    base_url: str | None = None
    seed: int = 0
    gif: bool = True
    build_facts: bool = True
    snap: bool = True
    image_detail: ImageDetail = LLM_IMAGE_DETAIL
    max_keyframes: int = JUDGE_MAX_KEYFRAMES
    initial_plan: str | None = None

    @field_validator("base_url")
    @classmethod
    def _without_password(cls, value: str | None) -> str | None:
        # the file is shared with the run; a password is given again on resume
        return None if value is None else redact_url(value)


class Builder(Protocol):
    def build(
        self, plan: AssemblyPlan, blockset: BlockSet, *, seed: int, out_dir: Path, gif: bool
    ) -> BuildSummary: ...


def iteration_seed(seed: int, index: int) -> int:
    """A spawn seed per iteration, derived from the run seed (DESIGN §7)."""
    return int(np.random.default_rng([seed, index]).integers(0, 2**31 - 1))


@dataclass
class Progress:
    """Where the loop reports what it is doing (stderr; silent under --json)."""

    say: Callable[[str], None] = lambda message: None


class RunStore:
    """The run directory: atomic writes, and reading back completed iterations."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def iteration_dir(self, index: int) -> Path:
        return self.root / "iterations" / f"{index:02d}"

    def rel(self, path: Path | None) -> str | None:
        if path is None:
            return None
        try:
            return str(Path(path).resolve().relative_to(self.root.resolve()))
        except ValueError:
            return str(path)

    def save_config(self, config: RunConfig) -> None:
        write_json_atomic(self.root / "config.json", config.model_dump(mode="json"))

    def load_config(self) -> RunConfig:
        """The run's config.json; anything unreadable in it is one `InputError` naming it."""
        path = self.root / "config.json"
        if not path.is_file():
            raise InputError(f"{self.root}: not an idfra run directory (no config.json)")
        data = read_json_file(path)
        try:
            return RunConfig.model_validate(data)
        except ValidationError as exc:
            raise InputError(f"{path}: not a run config ({_first_problem(exc)})") from None

    def start_iteration(self, index: int) -> None:
        """Empty the folder of an iteration about to be (re)done, and unmark later ones.

        A redone iteration must not keep files of its earlier attempt, and a later
        iteration built on that attempt is no longer complete.
        """
        clear_dir(self.iteration_dir(index))
        later = index + 1
        while self.iteration_dir(later).is_dir():
            (self.iteration_dir(later) / COMPLETE_MARKER).unlink(missing_ok=True)
            later += 1

    def save_iteration(self, record: IterationRecord) -> None:
        folder = self.iteration_dir(record.index)
        write_json_atomic(folder / "plan.json", record.plan.to_json())
        write_json_atomic(folder / "check.json", record.check.json_object())
        # execution.json is the builder's own record (see robot_builder)
        if record.feedback is not None:
            write_json_atomic(folder / "feedback.json", record.feedback.model_dump(mode="json"))
        # written last: its presence marks the iteration complete
        write_json_atomic(
            folder / COMPLETE_MARKER,
            {
                "index": record.index,
                "failed": record.failed,
                "render": self.rel(record.render),
                "extras": record.extras,
            },
            durable=True,
        )

    def load_iterations(self) -> list[IterationRecord]:
        """The complete iterations, in order, up to the first whose files cannot be read
        (that one is redone, with a warning naming the file)."""
        records: list[IterationRecord] = []
        index = 0
        while (self.iteration_dir(index) / COMPLETE_MARKER).is_file():
            try:
                records.append(self._load_iteration(index))
            except (InputError, ValidationError, KeyError, TypeError, ValueError) as exc:
                problem = _first_problem(exc) if isinstance(exc, ValidationError) else str(exc)
                warnings.warn(f"{problem}; iteration {index} is redone", stacklevel=2)
                break
            index += 1
        return records

    def _load_iteration(self, index: int) -> IterationRecord:
        folder = self.iteration_dir(index)
        meta = _read_json(folder / COMPLETE_MARKER)
        if not isinstance(meta, dict):
            raise InputError(f"{folder / COMPLETE_MARKER}: not an iteration record")
        plan = parse_plan(_read_json(folder / "plan.json"), source=str(folder / "plan.json"))
        check = _read_model(CheckReport, folder / "check.json")
        build = load_build(folder)
        feedback = None
        if (folder / "feedback.json").is_file():
            feedback = _read_model(Feedback, folder / "feedback.json")
        render = self.root / meta["render"] if meta.get("render") else None
        return IterationRecord(
            index=index,
            plan=plan,
            check=check,
            build=build,
            feedback=feedback,
            failed=meta.get("failed"),
            render=render,
            extras=meta.get("extras") or {},
        )

    def write_summary(
        self,
        config: RunConfig,
        records: list[IterationRecord],
        selection: Selection | None,
        usage: dict[str, Any],
    ) -> dict[str, Any]:
        """run.json, exactly the DESIGN §6 shape, paths relative to the run directory."""
        iterations = []
        for record in records:
            folder = self.iteration_dir(record.index)
            build = record.build
            iterations.append(
                {
                    "index": record.index,
                    "plan": self.rel(folder / "plan.json"),
                    "missing_blocks": record.check.missing_blocks,
                    "stable": record.check.stable,
                    "execution": None
                    if build is None
                    else {
                        "success": build.success,
                        "blocks_correct": build.blocks_correct,
                        "blocks_total": build.blocks_total,
                    },
                    "feedback": self.rel(folder / "feedback.json")
                    if record.feedback is not None
                    else None,
                }
            )
        final_plan = None
        if selection is not None:
            chosen = next(r for r in records if r.index == selection.iteration)
            write_json_atomic(self.root / "final_plan.json", chosen.plan.to_json())
            write_json_atomic(
                self.root / "selection.json",
                {
                    "iteration": selection.iteration,
                    "reason": selection.reason,
                    "bracket": selection.bracket,
                },
            )
            final_plan = "final_plan.json"
        summary = {
            "target": config.target,
            "blockset": config.blockset,
            "agent": config.agent,
            "model": config.model,
            "seed": config.seed,
            "iterations": iterations,
            "selected_iteration": selection.iteration if selection else None,
            "final_plan": final_plan,
            "usage": usage,
        }
        write_json_atomic(self.root / "run.json", summary, durable=True)
        return summary


def _read_json(path: Path) -> Any:
    return read_json_file(path)


ModelT = TypeVar("ModelT", bound=BaseModel)


def _read_model(model: type[ModelT], path: Path) -> ModelT:
    """A run file validated as `model`; any problem is an `InputError` naming the file."""
    try:
        return model.model_validate(_read_json(path))
    except ValidationError as exc:
        raise InputError(f"{path}: {_first_problem(exc)}") from None


def _first_problem(exc: ValidationError) -> str:
    error = exc.errors()[0]
    field = ".".join(str(part) for part in error["loc"]) or "(top level)"
    return f"field '{field}': {error['msg']}"


USAGE_FIELDS = ("calls", "input_tokens", "output_tokens", "images_sent", "cost_usd")


def usage_snapshot(agents: Agents) -> dict[str, float]:
    """The agents' model usage so far (zeros for agents that call no model)."""
    usage = agents.usage
    snapshot = usage() if callable(usage) else usage
    return {name: float(getattr(snapshot, name, 0) or 0) for name in USAGE_FIELDS}


def usage_of(agents: Agents) -> dict[str, Any]:
    """run.json's usage object."""
    snapshot = usage_snapshot(agents)
    return {
        "calls": int(snapshot["calls"]),
        "input_tokens": int(snapshot["input_tokens"]),
        "output_tokens": int(snapshot["output_tokens"]),
        "cost_usd": round(snapshot["cost_usd"], 6),
    }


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
    ) -> None:
        self.config = config
        self.agents = agents
        self.builder = builder
        self.store = store
        self.progress = progress or Progress()
        self.fallback_designer = fallback_designer
        self.blockset = load_blockset(config.blockset)
        self.ctx = Context(target=config.target, blockset=self.blockset, work_dir=store.root)
        self.timings: dict[str, float] = {"agents": 0.0, "build": 0.0, "render": 0.0}

    def run(self, records: list[IterationRecord] | None = None) -> dict[str, Any]:
        """Run (or continue) the loop; returns run.json's content."""
        history = list(records or [])
        self.store.save_config(self.config)
        for index in range(len(history), self.config.iterations):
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
            self.store.write_summary(self.config, history, None, usage_of(self.agents))
        self.progress.say("selecting the final design")
        selection = self._timed("agents", lambda: self.agents.selector.select(self.ctx, history))
        return self.store.write_summary(self.config, history, selection, usage_of(self.agents))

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
        self.progress.say(f"iteration {index + 1}/{total}: planning")
        plan, failed = self._next_plan(index, history)
        plan = resolve_heights(plan)
        if plan.target is None:
            plan = plan.model_copy(update={"target": self.config.target})
        check = check_plan(plan, self.blockset).report
        folder = self.store.iteration_dir(index)
        self.progress.say(
            f"iteration {index + 1}/{total}: building {len(plan.blocks)} blocks with the robot"
        )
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
            f"iteration {index + 1}/{total}: built {build.blocks_correct}/{build.blocks_total} "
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
