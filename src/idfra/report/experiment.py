"""The report of an experiment directory: Tables I and II, Fig. 5, a gallery of each target's
selected designs side by side, and the tasks with their runs."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from idfra.experiment.record import TaskRecord
from idfra.experiment.store import FIG5_FILE, ExperimentStore, ResultsSummary
from idfra.report.files import ImageSources
from idfra.report.markdown import Block, Table, parse_markdown

RUN_REPORT_NAME = "report.html"
TASK_COLUMNS = ("method", "target", "run", "seed", "status", "seconds", "cost_usd")
METHOD_NAMES = {"idfra": "IDfRA", "bloxnet": "Blox-Net"}


@dataclass
class Task:
    fields: dict[str, Any]
    run_dir: Path | None  # the task's run directory, when it exists inside the experiment
    report_href: str | None = None  # set once the run's own report is written
    error: str | None = None


@dataclass
class GalleryCell:
    """One method's selected design of a target in one run: its fitted render."""

    method: str
    run: int
    task: Task | None
    render: str | None


@dataclass
class GalleryRow:
    run: int
    cells: list[GalleryCell]


@dataclass
class TargetGallery:
    target: str
    rows: list[GalleryRow]


@dataclass
class ExperimentPage:
    kind: str
    title: str
    facts: list[tuple[str, str]]
    table1: list[Block]
    table2: list[Block]
    fig5: str | None
    fig5_table: Table | None
    counts: dict[str, int]
    cost_usd: dict[str, float]
    methods: list[str] = field(default_factory=list)
    gallery: list[TargetGallery] = field(default_factory=list)
    tasks: list[Task] = field(default_factory=list)
    task_columns: tuple[str, ...] = TASK_COLUMNS
    missing: list[str] = field(default_factory=list)


def method_name(method: str) -> str:
    return METHOD_NAMES.get(method, method)


def result_blocks(store: ExperimentStore, stem: str) -> list[Block]:
    """A results table as its Markdown (the paper's layout), else its CSV, else nothing."""
    markdown = store.result_text(f"{stem}.md")
    if markdown is not None:
        return parse_markdown(markdown, source=str(store.root / store.result(f"{stem}.md")))
    rows = store.result_csv(f"{stem}.csv")
    return [Block("table", table=Table(header=rows[0], rows=rows[1:]))] if rows else []


def _task(store: ExperimentStore, record: TaskRecord) -> Task:
    return Task(
        fields={k: getattr(record, k) for k in TASK_COLUMNS},
        run_dir=store.run_dir(record),
        error=record.error,
    )


def _fig5_table(summary: ResultsSummary | None) -> Table | None:
    fig5 = summary.fig5 if summary else None
    if fig5 is None or not fig5.iterations:
        return None

    def figure(value: float | None) -> str:
        return "-" if value is None else f"{value:.3f}"

    return Table(
        header=["iteration", "mean", "std"],
        rows=[
            [str(i), figure(m), figure(s)]
            for i, m, s in zip(fig5.iterations, fig5.mean, fig5.std, strict=False)
        ],
    )


def target_names(spec: dict[str, Any], records: list[TaskRecord]) -> list[str]:
    """The experiment's targets by name, in spec order (the tasks' when the spec says
    ``paper`` or lists them in another form)."""
    names: list[str] = []
    listed = spec.get("targets")
    for item in listed if isinstance(listed, list) else []:
        name = item.get("target") if isinstance(item, dict) else item
        if isinstance(name, str) and name not in names:
            names.append(name)
    for record in records:
        if record.target not in names:
            names.append(record.target)
    return names


def _facts(spec: dict[str, Any], targets: list[str], methods: list[str]) -> list[tuple[str, str]]:
    """The header's facts; the model only where the agents used one."""
    facts = [("targets", ", ".join(targets)), ("methods", ", ".join(map(method_name, methods)))]
    for key in ("runs", "seed", "agent"):
        if isinstance(spec.get(key), str | int) and not isinstance(spec.get(key), bool):
            facts.append((key, str(spec[key])))
    if spec.get("agent") == "llm" and isinstance(spec.get("model"), str):
        facts.append(("model", spec["model"]))
    return facts


def _gallery(
    store: ExperimentStore,
    images: ImageSources,
    targets: list[str],
    methods: list[str],
    tasks: dict[tuple[str, str, int], Task],
) -> list[TargetGallery]:
    """Per target, one row per run with each method's fitted render (Table I's images)."""
    evaluation = store.read_evaluation()
    entries = evaluation.renders if evaluation else []
    renders = {(r.method, r.target, r.run): r.image for r in entries}
    runs_of: dict[str, set[int]] = {}
    for _method, target, run in [*tasks, *renders]:
        runs_of.setdefault(target, set()).add(run)
    gallery = []
    for target in targets:
        rows = [
            GalleryRow(
                run=run,
                cells=[
                    GalleryCell(
                        method=method,
                        run=run,
                        task=tasks.get((method, target, run)),
                        render=images.src(renders.get((method, target, run))),
                    )
                    for method in methods
                ],
            )
            for run in sorted(runs_of.get(target, set()))
        ]
        gallery.append(TargetGallery(target=target, rows=rows))
    return gallery


def experiment_page(store: ExperimentStore, images: ImageSources) -> ExperimentPage:
    record = store.load_record()
    summary = store.read_summary()
    spec = record.spec or (summary.spec if summary else {})
    task_list = [_task(store, t) for t in record.tasks]
    pairs = zip(record.tasks, task_list, strict=True)
    tasks: dict[tuple[str, str, int], Task] = {(t.method, t.target, t.run): v for t, v in pairs}
    methods = [m for m in ("idfra", "bloxnet") if any(t.method == m for t in record.tasks)]
    listed = spec.get("methods")
    if isinstance(listed, list):
        methods += [m for m in listed if isinstance(m, str) and m not in methods]
    targets = target_names(spec, record.tasks)
    expected = {
        "table1.md or table1.csv": ("table1.md", "table1.csv"),
        "table2.md or table2.csv": ("table2.md", "table2.csv"),
        FIG5_FILE: (FIG5_FILE,),
        "summary.json": ("summary.json",),
    }
    name = spec.get("name")
    return ExperimentPage(
        kind="experiment",
        title=f"Experiment: {name if isinstance(name, str) else store.root.resolve().name}",
        facts=_facts(spec, targets, methods),
        table1=result_blocks(store, "table1"),
        table2=result_blocks(store, "table2"),
        fig5=images.src(store.result(FIG5_FILE)),
        fig5_table=_fig5_table(summary),
        counts=summary.tasks if summary else record.counts(),
        cost_usd=summary.cost_usd if summary else {},
        methods=methods,
        gallery=_gallery(store, images, targets, methods, tasks),
        tasks=task_list,
        missing=[
            store.result(label)
            for label, names in expected.items()
            if not any(store.has_result(n) for n in names)
        ],
    )
