"""The selected design of a run directory of either method: ``idfra run`` (run.json) or
``idfra bloxnet`` (bloxnet.json). Every evaluation that takes runs reads them through here.
"""

from __future__ import annotations

import json
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from idfra.errors import InputError

IDFRA_SUMMARY = "run.json"
BLOXNET_SUMMARY = "bloxnet.json"


@dataclass(frozen=True)
class SelectedDesign:
    """A run's chosen plan, with what it was designed for."""

    method: Literal["idfra", "bloxnet"]
    run_dir: Path
    target: str | None
    blockset: str | None
    plan_path: Path  # the selected plan (final_plan.json)
    render: Path | None  # the run's own render of it, if it has one


def run_method(run_dir: Path) -> Literal["idfra", "bloxnet"] | None:
    """Which method wrote ``run_dir`` (None: neither)."""
    if (run_dir / IDFRA_SUMMARY).is_file():
        return "idfra"
    if (run_dir / BLOXNET_SUMMARY).is_file():
        return "bloxnet"
    return None


def selected_design(run_dir: Path) -> SelectedDesign:
    """The selected design of a finished run of either method.

    Raises:
        InputError: not a run directory, or the run has no selected design yet.
    """
    method = run_method(run_dir)
    if method is None:
        raise InputError(
            f"{run_dir}: not an idfra run directory (no {IDFRA_SUMMARY} of idfra run, "
            f"no {BLOXNET_SUMMARY} of idfra bloxnet)"
        )
    name = IDFRA_SUMMARY if method == "idfra" else BLOXNET_SUMMARY
    summary = read_summary(run_dir / name)
    final = summary.get("final_plan")
    if method == "idfra":
        selected = summary.get("selected_iteration")
        folder = run_dir / "iterations" / f"{selected:02d}" if isinstance(selected, int) else None
        unit = "iteration"
    else:
        selected = summary.get("selected_candidate")
        folder = run_dir / "candidates" / f"{selected:02d}" if isinstance(selected, int) else None
        unit = "candidate"
    if folder is None or not isinstance(final, str) or not (run_dir / final).is_file():
        raise InputError(
            f"{run_dir}: the run has no selected {unit} or no final plan yet (unfinished run?)"
        )
    render = folder / "render.png"
    target = summary.get("target")
    blockset = summary.get("blockset")
    return SelectedDesign(
        method=method,
        run_dir=run_dir,
        target=target if isinstance(target, str) and target else None,
        blockset=blockset if isinstance(blockset, str) else None,
        plan_path=run_dir / final,
        render=render if render.is_file() else None,
    )


def read_summary(path: Path) -> dict[str, Any]:
    try:
        value = json.loads(path.read_text(encoding="utf-8"))
    except (OSError, UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise InputError(f"{path}: unreadable run file ({exc})") from None
    if not isinstance(value, dict):
        raise InputError(f"{path}: not a run summary (expected an object)")
    return value
