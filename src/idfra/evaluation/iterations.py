"""The iterative improvement evaluation (paper §IV-D), read from a run directory.

One row per iteration with the facts the paper's pairwise rule compares (missing blocks,
then stability, then resemblance) and what the robot build did. Nothing here calls a model;
the recognition figures per iteration are added by the caller when asked.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ValidationError

from idfra.errors import InputError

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


def read_run(run_dir: Path) -> dict[str, Any]:
    """A run directory's run.json (DESIGN §6)."""
    path = run_dir / "run.json"
    if not path.is_file() and (run_dir / "bloxnet.json").is_file():
        raise InputError(
            f"{run_dir}: a Blox-Net run has candidates, not iterations (evaluate recognition "
            "and feasibility take it)"
        )
    if not path.is_file():
        raise InputError(f"{run_dir}: not an idfra run directory (no run.json)")
    summary = _read_json(path)
    if not isinstance(summary, dict) or not isinstance(summary.get("iterations", []), list):
        raise InputError(f"{path}: not a run summary (expected an object with iterations)")
    return summary


def iteration_render(run_dir: Path, index: int) -> Path:
    """An iteration's render.png (the design in its planned colours)."""
    path = run_dir / "iterations" / f"{index:02d}" / "render.png"
    if not path.is_file():
        raise InputError(f"{run_dir}: iteration {index} has no render.png")
    return path


def iteration_rows(run_dir: Path) -> IterationsReport:
    """Every iteration recorded in run.json, with its plan, feedback and build facts."""
    summary = read_run(run_dir)
    selected = summary.get("selected_iteration")
    rows = []
    for entry in summary.get("iterations", []):
        if not isinstance(entry, dict) or not isinstance(entry.get("index"), int):
            raise InputError(f"{run_dir / 'run.json'}: an iteration without an index")
        index = entry["index"]
        folder = run_dir / "iterations" / f"{index:02d}"
        execution = entry.get("execution") or {}
        meta = _optional_json(folder / "iteration.json") or {}
        render = folder / "render.png"
        try:
            row = IterationRow(
                index=index,
                selected=index == selected,
                blocks_used=_blocks_used(run_dir, entry.get("plan")),
                missing_blocks=len(entry.get("missing_blocks") or []),
                stable=entry.get("stable"),
                blocks_correct=execution.get("blocks_correct"),
                blocks_total=execution.get("blocks_total"),
                success=execution.get("success"),
                resemblance=_resemblance(run_dir, entry.get("feedback")),
                failed=meta.get("failed") if isinstance(meta, dict) else None,
                render=str(render) if render.is_file() else None,
            )
        except ValidationError as exc:
            problem = exc.errors()[0]["msg"]
            raise InputError(f"{run_dir / 'run.json'}: iteration {index}: {problem}") from None
        rows.append(row)
    return IterationsReport(
        run=str(run_dir),
        target=summary.get("target"),
        blockset=summary.get("blockset"),
        selected_iteration=selected if isinstance(selected, int) else None,
        iterations=rows,
    )


def truncate(text: str | None, limit: int = RESEMBLANCE_CHARS) -> str:
    """One line of at most ``limit`` characters."""
    if not text:
        return "-"
    line = " ".join(text.split())
    return line if len(line) <= limit else line[: limit - 1] + "…"


def _blocks_used(run_dir: Path, plan_path: Any) -> int | None:
    plan = _optional_json(run_dir / plan_path) if isinstance(plan_path, str) else None
    if isinstance(plan, dict):
        plan = plan.get("blocks")
    return len(plan) if isinstance(plan, list) else None


def _resemblance(run_dir: Path, feedback_path: Any) -> str | None:
    if not isinstance(feedback_path, str):
        return None
    feedback = _optional_json(run_dir / feedback_path)
    text = feedback.get("resemblance") if isinstance(feedback, dict) else None
    return text if isinstance(text, str) else None


def _optional_json(path: Path) -> Any:
    return _read_json(path) if path.is_file() else None


def _read_json(path: Path) -> Any:
    try:
        return json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: unreadable run file ({exc})") from None
