"""The run directory (DESIGN §6): its files, written atomically and read back as models.

``run.json`` is a ``RunSummary``; each iteration folder holds ``plan.json``,
``check.json``, ``execution.json`` (an ``ExecutionResult`` with paths relative to the
folder, so a run directory can move), ``feedback.json`` and, written last to mark the
iteration complete, ``iteration.json``. Every path stored in a run file goes through
``relative_path``.

`RunStore` is the one reader of these files (the loop's resume, the report and the
evaluation): every file is read confined to the run directory (`ConfinedDir`) and validated
as its model, so a damaged or wrong-typed file is one `InputError` naming it.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel, Field

from idfra.agents.base import BuildSummary, Feedback, IterationRecord, Selection
from idfra.check import CheckReport
from idfra.confined import ConfinedStore, validated
from idfra.errors import InputError
from idfra.jsonfile import read_json_file
from idfra.outcome import ExecutionResult
from idfra.pipeline.run_config import RunConfig
from idfra.plan import AssemblyPlan, parse_plan
from idfra.storage import clear_dir, write_json_atomic

COMPLETE_MARKER = "iteration.json"
EXECUTION_FILE = "execution.json"
SUMMARY_FILE = "run.json"
CONFIG_FILE = "config.json"
SELECTION_FILE = "selection.json"
ITERATIONS_DIR = "iterations"
RENDER_FILE = "render.png"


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


class IterationFigures(BaseModel):
    """What an iteration cost: model usage and seconds per part (``iteration.json``)."""

    model_config = {"extra": "allow"}

    cost_usd: float = 0.0
    seconds: dict[str, float] = Field(default_factory=dict)


class IterationMeta(BaseModel):
    """``iteration.json``: the marker of a complete iteration."""

    index: int
    failed: str | None = None
    render: str | None = None  # relative to the run directory
    extras: dict[str, Any] = Field(default_factory=dict)

    def figures(self, source: str) -> IterationFigures:
        return validated(IterationFigures, self.extras.get("figures") or {}, f"{source} (figures)")


class SelectionFile(BaseModel):
    """``selection.json``: the Selector's choice, why, and its bracket."""

    iteration: int
    reason: str | None = None
    bracket: list[dict[str, Any]] = Field(default_factory=list)


@dataclass
class StoredIteration:
    """One complete iteration read back from its folder (paths relative to the run)."""

    index: int
    folder: str  # e.g. "iterations/03"
    meta: IterationMeta
    plan: AssemblyPlan
    check: CheckReport
    execution: ExecutionResult | None
    feedback: Feedback | None
    figures: IterationFigures

    def file(self, name: str) -> str:
        """A file of this iteration, relative to the run directory."""
        return f"{self.folder}/{name}"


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
def iteration_folder(index: int) -> str:
    """An iteration's folder relative to the run directory: ``iterations/NN``."""
    return f"{ITERATIONS_DIR}/{index:02d}"


class RunStore(ConfinedStore):
    """The run directory: atomic writes, and every read of its files (confined to it)."""

    def iteration_dir(self, index: int) -> Path:
        return self.root / iteration_folder(index)

    def rel(self, path: Path | None) -> str | None:
        return None if path is None else relative_path(path, self.root)

    def save_config(self, config: RunConfig) -> None:
        write_json_atomic(self.root / CONFIG_FILE, config.model_dump(mode="json"))

    # --- reading -----------------------------------------------------------------------
    def is_run_dir(self) -> bool:
        """Whether the directory holds an IDfRA run (its config or its summary)."""
        return any(self.files.find(name) for name in (CONFIG_FILE, SUMMARY_FILE))

    def read_model(self, model: type[ModelT], name: str | None, what: str) -> ModelT | None:
        """The run file ``name`` (relative to the run) as ``model``, or None when absent;
        ``what`` names the model in the message of a file of another shape."""
        return self.files.model(model, name, what)

    def read_plan(self, name: str | None) -> AssemblyPlan | None:
        """A plan file of the run, or None when absent."""
        path = self.files.find(name)
        return None if path is None else parse_plan(read_json_file(path), source=str(path))

    def read_config(self) -> RunConfig | None:
        """config.json, or None when the directory has none."""
        return self.read_model(RunConfig, CONFIG_FILE, "a run config")

    def load_config(self) -> RunConfig:
        """The run's config.json; anything unreadable in it is one `InputError` naming it."""
        config = self.read_config()
        if config is None:
            raise InputError(f"{self.root}: not an idfra run directory (no {CONFIG_FILE})")
        return config

    def read_summary(self) -> RunSummary | None:
        """run.json, or None when the run has not written one yet."""
        return self.read_model(RunSummary, SUMMARY_FILE, "a run summary")

    def load_summary(self) -> RunSummary:
        """run.json read back (bad input if missing or not of the DESIGN §6 shape)."""
        return self.required(
            self.read_summary(), f"{self.root / SUMMARY_FILE}: not a run summary (no such file)"
        )

    def read_selection(self) -> SelectionFile | None:
        """selection.json, or None before the Selector has chosen."""
        return self.read_model(SelectionFile, SELECTION_FILE, "a selection record")

    def complete_indices(self) -> list[int]:
        """The complete iterations' indices, in order: 0, 1, ... up to the first folder
        without its marker (a run still in progress shows what it has)."""
        indices: list[int] = []
        while self.files.find(f"{iteration_folder(len(indices))}/{COMPLETE_MARKER}"):
            indices.append(len(indices))
        return indices

    def read_iteration(self, index: int) -> StoredIteration:
        """A complete iteration's files, each validated; a damaged one is an `InputError`."""
        folder = iteration_folder(index)
        marker = f"{folder}/{COMPLETE_MARKER}"
        meta = self.read_model(IterationMeta, marker, "an iteration record")
        if meta is None:
            raise InputError(f"{self.root / folder}: no {COMPLETE_MARKER}")
        if meta.index != index:
            raise InputError(f"{self.root / marker}: index {meta.index} in the folder of {index}")
        plan = self.read_plan(f"{folder}/plan.json")
        if plan is None:
            raise InputError(f"{self.root / folder}: a complete iteration without plan.json")
        check = self.read_model(CheckReport, f"{folder}/check.json", "a check report")
        if check is None:
            raise InputError(f"{self.root / folder}: a complete iteration without check.json")
        return StoredIteration(
            index=index,
            folder=folder,
            meta=meta,
            plan=plan,
            check=check,
            execution=self.read_model(
                ExecutionResult, f"{folder}/{EXECUTION_FILE}", "an execution record"
            ),
            feedback=self.read_model(Feedback, f"{folder}/feedback.json", "a Judge's feedback"),
            figures=meta.figures(str(self.root / marker)),
        )

    def read_iterations(self) -> list[StoredIteration]:
        """Every complete iteration, strictly (the first damaged file is an `InputError`)."""
        return [self.read_iteration(index) for index in self.complete_indices()]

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
        for index in self.complete_indices():
            try:
                records.append(self._record(self.read_iteration(index)))
            except InputError as exc:
                warnings.warn(f"{exc}; iteration {index} is redone", stacklevel=2)
                break
        return records

    def _record(self, stored: StoredIteration) -> IterationRecord:
        render = self.files.find(stored.meta.render)
        return IterationRecord(
            index=stored.index,
            plan=stored.plan,
            check=stored.check,
            build=None
            if stored.execution is None
            else build_summary(stored.execution, self.iteration_dir(stored.index)),
            feedback=stored.feedback,
            failed=stored.meta.failed,
            render=render,
            extras=dict(stored.meta.extras),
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
