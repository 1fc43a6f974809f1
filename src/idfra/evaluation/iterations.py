"""The iterative improvement evaluation (paper §IV-D), read from a run directory.

One row per iteration with the facts the paper's pairwise rule compares (missing blocks,
then stability, then resemblance) and what the robot build did. Nothing here calls a model;
the recognition figures per iteration are added by the caller when asked.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

from pydantic import BaseModel

from idfra.agents.base import Feedback
from idfra.baseline.run_files import BloxNetStore
from idfra.errors import InputError
from idfra.pipeline.run_files import (
    COMPLETE_MARKER,
    RENDER_FILE,
    SUMMARY_FILE,
    IterationMeta,
    RunStore,
    iteration_folder,
)

RESEMBLANCE_CHARS = 80  # of the Judge's resemblance text in the table


class IterationRow(BaseModel):
    index: int
    selected: bool
    blocks_used: int | None  # None: plan.json unreadable
    missing_blocks: int
    stable: bool | None
    blocks_correct: int | None  # None: not built
    blocks_total: int | None
    success: bool | None
    resemblance: str | None  # the Judge's text, whole (the table truncates)
    failed: str | None = None  # why an agent failed in this iteration
    render: str | None = None
    recognition: dict[str, Any] | None = None  # top1_rate, mean_rank (with --recognition)


class IterationsReport(BaseModel):
    run: str
    target: str | None
    blockset: str | None
    selected_iteration: int | None
    iterations: list[IterationRow]


def run_store(run_dir: Path) -> RunStore:
    """The store of an IDfRA run directory (bad input for anything else)."""
    store = RunStore(run_dir)
    if store.files.find(SUMMARY_FILE) is None:
        if BloxNetStore(run_dir).is_bloxnet_dir():
            raise InputError(
                f"{run_dir}: a Blox-Net run has candidates, not iterations (evaluate "
                "recognition and feasibility take it)"
            )
        raise InputError(f"{run_dir}: not an idfra run directory (no {SUMMARY_FILE})")
    return store


def iteration_render(run_dir: Path, index: int) -> Path:
    """An iteration's render.png (the design in its planned colours)."""
    path = RunStore(run_dir).files.image(f"{iteration_folder(index)}/{RENDER_FILE}")
    if path is None:
        raise InputError(f"{run_dir}: iteration {index} has no render.png")
    return path


def iteration_rows(run_dir: Path) -> IterationsReport:
    """Every iteration recorded in run.json, with its plan, feedback and build facts."""
    store = run_store(run_dir)
    summary = store.load_summary()
    selected = summary.selected_iteration
    rows = []
    for entry in summary.iterations:
        folder = iteration_folder(entry.index)
        meta = store.read_model(IterationMeta, f"{folder}/{COMPLETE_MARKER}", "an iteration record")
        feedback = store.read_model(Feedback, entry.feedback, "a Judge's feedback")
        plan = store.read_plan(entry.plan)
        render = store.files.image(f"{folder}/{RENDER_FILE}")
        execution = entry.execution
        rows.append(
            IterationRow(
                index=entry.index,
                selected=entry.index == selected,
                blocks_used=None if plan is None else len(plan.blocks),
                missing_blocks=len(entry.missing_blocks),
                stable=entry.stable,
                blocks_correct=execution.blocks_correct if execution else None,
                blocks_total=execution.blocks_total if execution else None,
                success=execution.success if execution else None,
                resemblance=feedback.resemblance or None if feedback else None,
                failed=meta.failed if meta else None,
                render=str(render) if render else None,
            )
        )
    return IterationsReport(
        run=str(run_dir),
        target=summary.target,
        blockset=summary.blockset,
        selected_iteration=selected,
        iterations=rows,
    )


def truncate(text: str | None, limit: int = RESEMBLANCE_CHARS) -> str:
    """One line of at most ``limit`` characters."""
    if not text:
        return "-"
    line = " ".join(text.split())
    return line if len(line) <= limit else line[: limit - 1] + "…"
