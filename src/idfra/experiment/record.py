"""``DIR/experiment.json``: the spec and one record per task, rewritten atomically as tasks end."""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel

from idfra.experiment.spec import ExperimentSpec, parse_spec
from idfra.experiment.tasks import Task
from idfra.storage import write_json_atomic

RECORD_FILE = "experiment.json"


class WorkerInfo(BaseModel):
    host: str
    pid: int
    max_rss_mb: float | None = None  # the worker's peak resident memory after the task
    node_id: str | None = None  # the Ray node that ran the task (None: no Ray)


class TaskRecord(BaseModel):
    """One task as experiment.json has it (``run_dir`` relative to the experiment directory)."""

    method: Literal["idfra", "bloxnet"]
    target: str
    blocks: str
    run: int
    seed: int
    status: Literal["pending", "completed", "failed"] = "pending"
    seconds: float | None = None  # of the last attempt
    worker: WorkerInfo | None = None
    cost_usd: float = 0.0
    run_dir: str
    attempts: int = 0
    error: str | None = None

    @classmethod
    def of(cls, task: Task, root: Path) -> TaskRecord:
        return cls(
            method=task.method,
            target=task.target,
            blocks=task.blocks,
            run=task.run,
            seed=task.seed,
            run_dir=str(task.run_dir(root).relative_to(root)),
        )

    @property
    def key(self) -> str:
        return f"{self.method}/{self.run_dir}"


class ExperimentRecord(BaseModel):
    spec: dict[str, Any]
    tasks: list[TaskRecord]

    def parsed_spec(self, source: str) -> ExperimentSpec:
        return parse_spec(self.spec, source=f"{source} (spec)")

    def find(self, task: Task, root: Path) -> TaskRecord:
        run_dir = str(task.run_dir(root).relative_to(root))
        return next(t for t in self.tasks if t.run_dir == run_dir)

    def counts(self) -> dict[str, int]:
        return {
            "total": len(self.tasks),
            "completed": sum(t.status == "completed" for t in self.tasks),
            "failed": sum(t.status == "failed" for t in self.tasks),
        }


def spec_json(spec: ExperimentSpec) -> dict[str, Any]:
    return spec.model_dump(mode="json")


def load_record(root: Path) -> ExperimentRecord:
    """An experiment directory's record (read by its `ExperimentStore`).

    Raises:
        InputError: no experiment.json, or not one.
    """
    from idfra.experiment.store import ExperimentStore

    return ExperimentStore(Path(root)).load_record()


def save_record(root: Path, record: ExperimentRecord) -> None:
    write_json_atomic(Path(root) / RECORD_FILE, record.model_dump(mode="json"))
