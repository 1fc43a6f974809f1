"""The selected design of a run directory of either method: ``idfra run`` (run.json) or
``idfra bloxnet`` (bloxnet.json). Every evaluation that takes runs reads them through here,
and this reads them through the run directories' stores (confined to each directory).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Literal

from idfra.baseline.run_files import BloxNetStore, candidate_folder
from idfra.errors import InputError
from idfra.pipeline.run_files import RENDER_FILE, RunStore, iteration_folder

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
    if RunStore(run_dir).files.find(IDFRA_SUMMARY):
        return "idfra"
    if BloxNetStore(run_dir).is_bloxnet_dir():
        return "bloxnet"
    return None


def selected_design(run_dir: Path) -> SelectedDesign:
    """The selected design of a finished run of either method.

    Raises:
        InputError: not a run directory, a damaged summary, or no selected design yet.
    """
    method = run_method(run_dir)
    if method is None:
        raise InputError(
            f"{run_dir}: not an idfra run directory (no {IDFRA_SUMMARY} of idfra run, "
            f"no {BLOXNET_SUMMARY} of idfra bloxnet)"
        )
    if method == "idfra":
        store = RunStore(run_dir)
        summary = store.load_summary()
        selected, final = summary.selected_iteration, summary.final_plan
        target, blockset = summary.target, summary.blockset
        folder = None if selected is None else iteration_folder(selected)
        files, unit = store.files, "iteration"
    else:
        blox = BloxNetStore(run_dir)
        bsummary = blox.load_summary()
        selected, final = bsummary.selected_candidate, bsummary.final_plan
        target, blockset = bsummary.target, bsummary.blockset
        folder = None if selected is None else candidate_folder(selected)
        files, unit = blox.files, "candidate"
    plan_path = files.find(final)
    if folder is None or plan_path is None:
        raise InputError(
            f"{run_dir}: the run has no selected {unit} or no final plan yet (unfinished run?)"
        )
    return SelectedDesign(
        method=method,
        run_dir=run_dir,
        target=target or None,
        blockset=blockset,
        plan_path=plan_path,
        render=files.image(f"{folder}/{RENDER_FILE}"),
    )
