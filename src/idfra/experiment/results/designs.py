"""The designs an experiment's evaluation compares: each task's selected plan, rendered the
same way for both methods (settled, planned colours, the camera fitted to the structure)."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

from idfra.evaluation.runs import selected_design
from idfra.experiment.record import ExperimentRecord
from idfra.storage import slugify

RESULTS_DIR = "results"
RENDERS_DIR = "renders"


@dataclass(frozen=True)
class Design:
    """One task's selected design and its fitted render."""

    method: str
    target: str
    blocks: str
    run: int
    run_dir: Path
    plan_path: Path
    render: Path  # the fitted render (results/renders/...)
    fill: float  # how much of the render's shorter side the structure spans


def collect_designs(record: ExperimentRecord, root: Path) -> list[Design]:
    """Every completed task's design, in task order; renders are made once and kept."""
    from idfra.errors import InputError
    from idfra.experiment.record import RECORD_FILE
    from idfra.experiment.store import ExperimentStore
    from idfra.plan import load_plan
    from idfra.render import render_plan_fitted, save_png

    store = ExperimentStore(root)
    designs = []
    for task in record.tasks:
        if task.status != "completed":
            continue
        run_dir = store.run_dir(task)
        if run_dir is None:
            raise InputError(
                f"{root / RECORD_FILE}: task {task.key}: its run directory {task.run_dir!r} "
                "is not a folder inside the experiment"
            )
        chosen = selected_design(run_dir)
        render = (
            root / RESULTS_DIR / RENDERS_DIR / task.method / slugify(task.target)
            / f"{task.run}.png"
        )  # fmt: skip
        fitted = render_plan_fitted(load_plan(chosen.plan_path))
        save_png(fitted.image, render)
        designs.append(
            Design(
                method=task.method,
                target=task.target,
                blocks=task.blocks,
                run=task.run,
                run_dir=run_dir,
                plan_path=chosen.plan_path,
                render=render,
                fill=fitted.fill,
            )
        )
    return designs
