"""An experiment directory read back as models: ``experiment.json``, the tasks' run
directories and the result files under ``results/``.

`ExperimentStore` is the one reader of these files (the report, the evaluation and resume):
it reads confined to the directory like `RunStore`, so a ``run_dir`` or a render path that
leads outside is absent, and a damaged or wrong-typed file is one `InputError` naming it.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import Field

from idfra.confined import ConfinedStore, LenientModel
from idfra.experiment.record import RECORD_FILE, ExperimentRecord, TaskRecord

RESULTS_DIR = "results"
SUMMARY_FILE = "summary.json"
EVALUATION_FILE = "evaluation.json"
FIG5_FILE = "fig5.png"


class Fig5Summary(LenientModel):
    iterations: list[int] = Field(default_factory=list)
    mean: list[float | None] = Field(default_factory=list)
    std: list[float | None] = Field(default_factory=list)


class ResultsSummary(LenientModel):
    """``results/summary.json``."""

    spec: dict[str, Any] = Field(default_factory=dict)
    tasks: dict[str, int] = Field(default_factory=dict)
    fig5: Fig5Summary = Field(default_factory=Fig5Summary)
    cost_usd: dict[str, float] = Field(default_factory=dict)


class RenderEntry(LenientModel):
    """One selected design's fitted render (the image Table I ranks)."""

    method: str
    target: str
    run: int
    image: str  # relative to the experiment directory
    fill: float | None = None


class EvaluationRecord(LenientModel):
    """``results/evaluation.json``: who evaluated, and the fitted renders."""

    evaluator_model: str | None = None
    designer_model: str | None = None
    renders: list[RenderEntry] = Field(default_factory=list)


class ExperimentStore(ConfinedStore):
    """An experiment directory, read confined to it."""

    def is_experiment_dir(self) -> bool:
        return self.files.find(RECORD_FILE) is not None

    def load_record(self) -> ExperimentRecord:
        """experiment.json; missing or of another shape is an `InputError`."""
        return self.required(
            self.files.model(ExperimentRecord, RECORD_FILE, "an experiment record"),
            f"{self.root}: not an experiment directory (no {RECORD_FILE})",
        )

    def run_dir(self, task: TaskRecord) -> Path | None:
        """The task's run directory (under the root as given) when it exists inside the
        experiment directory; None otherwise."""
        if not self.files.is_dir(task.run_dir):
            return None
        return self.root / task.run_dir

    def result(self, name: str) -> str:
        """A results file's path relative to the experiment directory."""
        return f"{RESULTS_DIR}/{name}"

    def result_text(self, name: str) -> str | None:
        return self.files.text(self.result(name))

    def result_csv(self, name: str) -> list[list[str]] | None:
        return self.files.csv_rows(self.result(name))

    def has_result(self, name: str) -> bool:
        return self.files.find(self.result(name)) is not None

    def read_summary(self) -> ResultsSummary | None:
        summary: ResultsSummary | None = self.files.model(
            ResultsSummary, self.result(SUMMARY_FILE), "a results summary"
        )
        return summary

    def read_evaluation(self) -> EvaluationRecord | None:
        evaluation: EvaluationRecord | None = self.files.model(
            EvaluationRecord, self.result(EVALUATION_FILE), "an evaluation record"
        )
        return evaluation
