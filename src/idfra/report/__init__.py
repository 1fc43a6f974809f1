"""The HTML report of a run (IDfRA or Blox-Net) or an experiment directory.

A report is one HTML file with its images inlined and its JavaScript (three.js, vendored
in the package) embedded, so opening it makes no request to any host. An experiment's
report links to one report per task, written into each task's run directory with the
images linked beside it rather than copied.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

from idfra.baseline.run_files import BloxNetStore
from idfra.errors import IdfraError, InputError
from idfra.experiment.store import ExperimentStore
from idfra.pipeline.run_files import RunStore
from idfra.report.bloxnet import bloxnet_page
from idfra.report.experiment import RUN_REPORT_NAME, experiment_page
from idfra.report.files import ImageSources, relative_link
from idfra.report.pages import render_page
from idfra.report.run import run_page
from idfra.storage import write_bytes_atomic

DEFAULT_REPORT_NAME = "report.html"

__all__ = ["DEFAULT_REPORT_NAME", "ReportResult", "report_kind", "write_report"]


@dataclass
class ReportResult:
    kind: str  # "run" | "bloxnet" | "experiment"
    path: Path
    run_reports: list[Path] = field(default_factory=list)  # an experiment's per-task pages


def report_kind(directory: Path) -> str:
    """Which kind of directory this is; bad input when it is none of them."""
    if not directory.is_dir():
        raise InputError(f"{directory}: no such directory")
    if ExperimentStore(directory).is_experiment_dir():
        return "experiment"
    if BloxNetStore(directory).is_bloxnet_dir():
        return "bloxnet"
    if RunStore(directory).is_run_dir():
        return "run"
    raise InputError(
        f"{directory}: not a run directory (no run.json or config.json), "
        "a Blox-Net directory (no bloxnet.json) or an experiment (no experiment.json)"
    )


def _write(path: Path, html: str) -> None:
    try:
        write_bytes_atomic(path, html.encode("utf-8"))
    except OSError as exc:
        raise InputError(f"{path}: cannot write the report ({exc.strerror})") from None


def _run_html(directory: Path, kind: str, out: Path, *, inline: bool) -> str:
    if kind == "bloxnet":
        blox = BloxNetStore(directory)
        blox_page = bloxnet_page(blox, ImageSources(blox.files, out, inline=inline))
        return render_page("bloxnet.html.j2", blox_page)
    store = RunStore(directory)
    page = run_page(store, ImageSources(store.files, out, inline=inline))
    return render_page("run.html.j2", page)


def write_report(
    directory: Path,
    out: Path | None = None,
    *,
    progress: Callable[[int, int], None] | None = None,
) -> ReportResult:
    """Write the report of ``directory`` to ``out`` (default: ``directory/report.html``).

    Args:
        directory: a run, Blox-Net or experiment directory (relative paths are taken from
            the working directory).
        out: the HTML file to write.
        progress: told ``(done, total)`` as an experiment's run reports are written.
    """
    directory = Path(directory)
    kind = report_kind(directory)
    out = Path(out) if out is not None else directory / DEFAULT_REPORT_NAME
    if out.is_dir():
        raise InputError(f"{out}: is a directory; --out wants a file name such as report.html")
    if kind != "experiment":
        _write(out, _run_html(directory, kind, out, inline=True))
        return ReportResult(kind, out)
    store = ExperimentStore(directory)
    page = experiment_page(store, ImageSources(store.files, out, inline=True))
    written = []
    with_runs = [task for task in page.tasks if task.run_dir is not None]
    for done, task in enumerate(with_runs):
        if progress is not None:
            progress(done, len(with_runs))
        if task.run_dir is None:
            continue
        target = task.run_dir / RUN_REPORT_NAME
        try:
            task_kind = report_kind(task.run_dir)
            _write(target, _run_html(task.run_dir, task_kind, target, inline=False))
        except IdfraError as exc:
            task.error = task.error or f"no report: {exc}"
            continue
        task.report_href = relative_link(out, target)
        written.append(target)
    if progress is not None:
        progress(len(with_runs), len(with_runs))
    _write(out, render_page("experiment.html.j2", page))
    return ReportResult(kind, out, written)
