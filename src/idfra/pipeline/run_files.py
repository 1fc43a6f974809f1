"""The run directory (DESIGN §6): its files, written atomically and read back as models.

``run.json`` is a ``RunSummary``; each iteration folder holds ``plan.json``,
``check.json``, ``execution.json`` (an ``ExecutionResult`` with paths relative to the
folder, so a run directory can move), ``feedback.json`` and, written last to mark the
iteration complete, ``iteration.json``. Every path stored in a run file goes through
``relative_path``.
"""

from __future__ import annotations

import warnings
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, ValidationError

from idfra.agents.base import BuildSummary, Feedback, IterationRecord, Selection
from idfra.check import CheckReport
from idfra.errors import InputError
from idfra.jsonfile import read_json_file
from idfra.outcome import ExecutionResult
from idfra.pipeline.run_config import RunConfig
from idfra.plan import parse_plan
from idfra.storage import clear_dir, write_json_atomic

COMPLETE_MARKER = "iteration.json"
EXECUTION_FILE = "execution.json"
SUMMARY_FILE = "run.json"


class ExecutionCounts(BaseModel):
    success: bool
    blocks_correct: int
    blocks_total: int


class IterationEntry(BaseModel):
    """One iteration in ``run.json`` (paths relative to the run directory)."""

    index: int
    plan: str | None
    missing_blocks: list[str]
    stable: bool | None
    execution: ExecutionCounts | None
    feedback: str | None


class UsageTotals(BaseModel):
    calls: int = 0
    input_tokens: int = 0
    output_tokens: int = 0
    cost_usd: float = 0.0


class StopReason(BaseModel):
    """Why the loop stopped: all iterations done, or converged under ``--patience``."""

    reason: str
    iterations_run: int


class RunSummary(BaseModel):
    """``run.json``, the DESIGN §6 shape, and why the run stopped."""

    target: str
    blockset: str
    agent: str
    model: str | None
    seed: int
    iterations: list[IterationEntry]
    selected_iteration: int | None
    final_plan: str | None
    usage: UsageTotals
    stop: StopReason | None = None


def relative_path(path: str | Path, folder: Path) -> str:
    """``path`` relative to ``folder`` where it lies inside it, else as given."""
    try:
        return str(Path(path).resolve().relative_to(folder.resolve()))
    except ValueError:
        return str(path)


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


# --- execution.json ----------------------------------------------------------------------
def save_execution(result: ExecutionResult, folder: Path) -> ExecutionResult:
    """Write ``execution.json`` in ``folder`` with paths relative to it; return what was stored."""
    stored = result.model_copy(
        update={
            "keyframes": [
                k.model_copy(update={"path": Path(relative_path(k.path, folder))})
                for k in result.keyframes
            ],
            "views": {name: relative_path(p, folder) for name, p in result.views.items()},
            "gif": None if result.gif is None else relative_path(result.gif, folder),
        }
    )
    write_json_atomic(folder / EXECUTION_FILE, stored.to_json())
    return stored


def build_summary(stored: ExecutionResult, folder: Path) -> BuildSummary:
    """The agents' view of a build stored in ``folder``: built blocks, absolute keyframes."""
    return BuildSummary(
        success=stored.success,
        blocks_correct=stored.blocks_correct,
        blocks_total=stored.blocks_total,
        missing_blocks=list(stored.missing_blocks),
        blocks=[b for b in stored.blocks if b.built],
        events=list(stored.events),
        keyframes=[k.model_copy(update={"path": folder / k.path}) for k in stored.all_keyframes()],
        gif=folder / stored.gif if stored.gif else None,
    )


def load_build(folder: Path) -> BuildSummary | None:
    """The build stored in an iteration folder, or None when the robot did not build."""
    path = folder / EXECUTION_FILE
    if not path.is_file():
        return None
    try:
        stored = ExecutionResult.model_validate(_read_json(path))
    except ValueError as exc:
        raise InputError(f"{path}: not an execution record ({exc})") from None
    return build_summary(stored, folder)


# --- the run directory -------------------------------------------------------------------
class RunStore:
    """The run directory: atomic writes, and reading back completed iterations."""

    def __init__(self, root: Path) -> None:
        self.root = root

    def iteration_dir(self, index: int) -> Path:
        return self.root / "iterations" / f"{index:02d}"

    def rel(self, path: Path | None) -> str | None:
        return None if path is None else relative_path(path, self.root)

    def save_config(self, config: RunConfig) -> None:
        write_json_atomic(self.root / "config.json", config.model_dump(mode="json"))

    def load_config(self) -> RunConfig:
        """The run's config.json; anything unreadable in it is one `InputError` naming it."""
        path = self.root / "config.json"
        if not path.is_file():
            raise InputError(f"{self.root}: not an idfra run directory (no config.json)")
        try:
            return RunConfig.model_validate(_read_json(path))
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
        usage: UsageTotals,
        stop: StopReason | None = None,
    ) -> dict[str, Any]:
        """Write run.json (paths relative to the run directory); return its content."""
        iterations = []
        for record in records:
            folder = self.iteration_dir(record.index)
            build = record.build
            iterations.append(
                IterationEntry(
                    index=record.index,
                    plan=self.rel(folder / "plan.json"),
                    missing_blocks=record.check.missing_blocks,
                    stable=record.check.stable,
                    execution=None
                    if build is None
                    else ExecutionCounts(
                        success=build.success,
                        blocks_correct=build.blocks_correct,
                        blocks_total=build.blocks_total,
                    ),
                    feedback=self.rel(folder / "feedback.json")
                    if record.feedback is not None
                    else None,
                )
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
        summary = RunSummary(
            target=config.target,
            blockset=config.blockset,
            agent=config.agent,
            model=config.model,
            seed=config.seed,
            iterations=iterations,
            selected_iteration=selection.iteration if selection else None,
            final_plan=final_plan,
            usage=usage,
            stop=stop,
        )
        content = summary.model_dump(mode="json")
        write_json_atomic(self.root / SUMMARY_FILE, content, durable=True)
        return content

    def load_summary(self) -> RunSummary:
        """run.json read back (bad input if missing or not of the DESIGN §6 shape)."""
        path = self.root / SUMMARY_FILE
        try:
            return RunSummary.model_validate(_read_json(path))
        except ValueError as exc:
            raise InputError(f"{path}: not a run summary ({exc})") from None
