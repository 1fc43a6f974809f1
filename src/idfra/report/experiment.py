"""The report of an experiment directory: Tables I and II, Fig. 5, the tasks and their runs."""

from __future__ import annotations

import csv
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from idfra.errors import InputError
from idfra.report.files import ImageSources, read_json, read_json_if
from idfra.report.markdown import Block, Table, parse_markdown

EXPERIMENT_FILE = "experiment.json"
RESULTS_DIR = "results"
RUN_REPORT_NAME = "report.html"
TASK_COLUMNS = ("method", "target", "run", "seed", "status", "seconds", "cost_usd")


@dataclass
class Task:
    fields: dict[str, Any]
    run_dir: Path | None  # the task's run directory, when it exists
    report_href: str | None = None  # set once the run's own report is written
    error: str | None = None


@dataclass
class ExperimentPage:
    kind: str
    title: str
    spec: dict[str, Any]
    table1: list[Block]
    table2: list[Block]
    fig5: str | None
    fig5_table: Table | None
    counts: dict[str, Any]
    cost_usd: dict[str, Any]
    tasks: list[Task] = field(default_factory=list)
    task_columns: tuple[str, ...] = TASK_COLUMNS
    missing: list[str] = field(default_factory=list)


def is_experiment_dir(path: Path) -> bool:
    return (path / EXPERIMENT_FILE).is_file()


def csv_table(path: Path) -> Table | None:
    if not path.is_file():
        return None
    with path.open(newline="", encoding="utf-8") as handle:
        rows = [row for row in csv.reader(handle) if row]
    return Table(header=rows[0], rows=rows[1:]) if rows else None


def result_blocks(results: Path, stem: str) -> list[Block]:
    """A results table as its Markdown (the paper's layout), else its CSV, else nothing."""
    markdown = results / f"{stem}.md"
    if markdown.is_file():
        return parse_markdown(markdown.read_text(encoding="utf-8"))
    table = csv_table(results / f"{stem}.csv")
    return [Block("table", table=table)] if table else []


def _tasks(record: dict[str, Any], root: Path) -> list[Task]:
    raw = record.get("tasks") or []
    if isinstance(raw, dict):
        raw = list(raw.values())
    if not isinstance(raw, list):
        raise InputError(f"{root / EXPERIMENT_FILE}: 'tasks' is neither a list nor an object")
    tasks = []
    for entry in raw:
        if not isinstance(entry, dict):
            continue
        run_dir = entry.get("run_dir")
        folder = (root / run_dir).resolve() if run_dir else None
        inside_root = folder is not None and folder.is_relative_to(root.resolve())
        tasks.append(
            Task(
                fields={k: entry.get(k) for k in TASK_COLUMNS},
                run_dir=folder if inside_root and folder and folder.is_dir() else None,
                error=entry.get("error"),
            )
        )
    return tasks


def _fig5_table(summary: dict[str, Any]) -> Table | None:
    fig5 = summary.get("fig5") or {}
    iterations = fig5.get("iterations") or []
    if not iterations:
        return None
    mean, std = fig5.get("mean") or [], fig5.get("std") or []
    return Table(
        header=["iteration", "mean", "std"],
        rows=[
            [str(i), f"{m:.3f}" if m is not None else "-", f"{s:.3f}" if s is not None else "-"]
            for i, m, s in zip(iterations, mean, std, strict=False)
        ],
    )


def experiment_page(root: Path, images: ImageSources) -> ExperimentPage:
    record = read_json(root / EXPERIMENT_FILE)
    if not isinstance(record, dict):
        raise InputError(f"{root / EXPERIMENT_FILE}: not a JSON object")
    results = root / RESULTS_DIR
    summary = read_json_if(results / "summary.json") or {}
    spec = record.get("spec") or summary.get("spec") or {}
    expected = {
        "table1.md or table1.csv": ("table1.md", "table1.csv"),
        "table2.md or table2.csv": ("table2.md", "table2.csv"),
        "fig5.png": ("fig5.png",),
        "summary.json": ("summary.json",),
    }
    return ExperimentPage(
        kind="experiment",
        title=f"Experiment: {spec.get('name', root.name)}",
        spec=spec,
        table1=result_blocks(results, "table1"),
        table2=result_blocks(results, "table2"),
        fig5=images.src(results / "fig5.png"),
        fig5_table=_fig5_table(summary),
        counts=summary.get("tasks") or {},
        cost_usd=summary.get("cost_usd") or {},
        tasks=_tasks(record, root),
        missing=[
            f"{RESULTS_DIR}/{label}"
            for label, names in expected.items()
            if not any((results / name).is_file() for name in names)
        ],
    )


def link(page: Path, target: Path) -> str:
    return Path(os.path.relpath(target.resolve(), page.resolve().parent)).as_posix()
