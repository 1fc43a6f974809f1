"""The report of one IDfRA run directory: header, timeline, bracket, 3-D scenes, chart."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from idfra.check import CheckReport
from idfra.errors import InputError
from idfra.plan import AssemblyPlan, parse_plan
from idfra.report.changes import PlanChanges, plan_changes
from idfra.report.chart import Chart, IterationPoint, iteration_chart
from idfra.report.files import ImageSources, read_json, read_json_if
from idfra.report.scene import scene_blocks

ITERATIONS_DIR = "iterations"
COMPLETE_MARKER = "iteration.json"
FEEDBACK_TEXT_FIELDS = (
    ("resemblance", "Resemblance"),
    ("unavailable_blocks", "Unavailable blocks"),
    ("missing_block_impact", "Impact of missing blocks"),
)


@dataclass
class Robot:
    success: bool
    blocks_placed: int
    blocks_correct: int
    blocks_total: int
    events: list[dict[str, Any]]
    wall_seconds: float | None


@dataclass
class IterationCard:
    index: int
    failed: str | None
    render: str | None
    keyframes: list[tuple[str, str]]  # (what it shows, src)
    views: list[tuple[str, str]]
    gif: str | None
    check: CheckReport
    robot: Robot | None
    feedback: dict[str, Any] | None
    feedback_texts: list[tuple[str, str]]
    changes: PlanChanges | None
    blocks_used: int
    seconds: float | None
    cost_usd: float | None


@dataclass
class Header:
    title: str
    fields: list[tuple[str, str]]


@dataclass
class RunPage:
    kind: str
    header: Header
    cards: list[IterationCard]
    selected: int | None
    selection_reason: str | None
    bracket_columns: list[str]
    bracket: list[dict[str, Any]]
    chart: Chart | None
    scenes: list[dict[str, Any]] = field(default_factory=list)
    default_scene: int = 0


def is_run_dir(path: Path) -> bool:
    return (path / "config.json").is_file() or (path / "run.json").is_file()


def load_plan_file(path: Path) -> AssemblyPlan:
    return parse_plan(read_json(path), source=str(path))


def money(value: Any) -> str:
    return "-" if value is None else f"${float(value):.4f}"


def seconds_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f} s"


def _robot(execution: dict[str, Any] | None) -> Robot | None:
    if execution is None:
        return None
    blocks = execution.get("blocks", [])
    return Robot(
        success=bool(execution.get("success")),
        blocks_placed=sum(1 for b in blocks if b.get("placed")),
        blocks_correct=int(execution.get("blocks_correct", 0)),
        blocks_total=int(execution.get("blocks_total", len(blocks))),
        events=list(execution.get("events", [])),
        wall_seconds=execution.get("wall_seconds"),
    )


def _keyframes(
    folder: Path, execution: dict[str, Any] | None, images: ImageSources
) -> list[tuple[str, str]]:
    """The build's keyframes in order, each with a caption from its file name."""
    frames = []
    for entry in (execution or {}).get("keyframes", []):
        relative = entry.get("path") if isinstance(entry, dict) else entry
        if not isinstance(relative, str) or not relative:
            continue
        src = images.src(folder / relative)
        if src:
            frames.append((Path(relative).stem.replace("_", " "), src))
    return frames


def _feedback_texts(feedback: dict[str, Any] | None) -> list[tuple[str, str]]:
    if not feedback:
        return []
    return [(label, str(feedback[key])) for key, label in FEEDBACK_TEXT_FIELDS if feedback.get(key)]


def bracket_table(bracket: list[dict[str, Any]]) -> tuple[list[str], list[dict[str, Any]]]:
    """The bracket's columns (every key, in order of first appearance) and rows."""
    columns: list[str] = []
    for match in bracket:
        columns.extend(key for key in match if key not in columns)
    return columns, bracket


def iteration_folders(root: Path) -> list[Path]:
    """The complete iterations' folders, in order (an iteration is complete once its marker
    is written, so a run still in progress shows what it has)."""
    folders = []
    index = 0
    while (root / ITERATIONS_DIR / f"{index:02d}" / COMPLETE_MARKER).is_file():
        folders.append(root / ITERATIONS_DIR / f"{index:02d}")
        index += 1
    return folders


def run_page(root: Path, images: ImageSources) -> RunPage:
    """Everything the run template shows, read from the run directory ``root``."""
    config = read_json_if(root / "config.json") or {}
    summary = read_json_if(root / "run.json") or {}
    selection = read_json_if(root / "selection.json") or {}
    folders = iteration_folders(root)
    if not folders and not summary:
        raise InputError(f"{root}: an idfra run directory with no complete iteration")
    cards: list[IterationCard] = []
    scenes: list[dict[str, Any]] = []
    previous: AssemblyPlan | None = None
    total_seconds = 0.0
    for folder in folders:
        meta = read_json(folder / COMPLETE_MARKER)
        plan = load_plan_file(folder / "plan.json")
        check = CheckReport.model_validate(read_json(folder / "check.json"))
        execution = read_json_if(folder / "execution.json")
        feedback = read_json_if(folder / "feedback.json")
        figures = (meta.get("extras") or {}).get("figures") or {}
        seconds = (figures.get("seconds") or {}).get("total")
        total_seconds += float(seconds or 0.0)
        views = (execution or {}).get("views") or {}
        index = int(meta.get("index", len(cards)))
        cards.append(
            IterationCard(
                index=index,
                failed=meta.get("failed"),
                render=images.src(root / meta["render"]) if meta.get("render") else None,
                keyframes=_keyframes(folder, execution, images),
                views=[(name, s) for name, p in views.items() if (s := images.src(folder / p))],
                gif=images.src(folder / execution["gif"])
                if execution and execution.get("gif")
                else None,
                check=check,
                robot=_robot(execution),
                feedback=feedback,
                feedback_texts=_feedback_texts(feedback),
                changes=plan_changes(previous, plan) if previous is not None else None,
                blocks_used=len(plan.blocks),
                seconds=seconds,
                cost_usd=figures.get("cost_usd"),
            )
        )
        scenes.append({"label": f"iteration {index}", "blocks": scene_blocks(plan, check)})
        previous = plan
    usage = summary.get("usage") or {}
    target = summary.get("target") or config.get("target") or "?"
    model = summary.get("model") or config.get("model")
    header = Header(
        title=f"IDfRA run: {target}",
        fields=[
            ("Target", str(target)),
            ("Block set", str(summary.get("blockset") or config.get("blockset") or "?")),
            ("Agent", str(summary.get("agent") or config.get("agent") or "?")),
            ("Model", str(model) if model else "none (offline)"),
            ("Seed", str(summary.get("seed", config.get("seed", "?")))),
            ("Iterations", f"{len(cards)} of {config.get('iterations', len(cards))}"),
            ("Model calls", str(usage.get("calls", 0))),
            ("Cost", money(usage.get("cost_usd"))),
            ("Time", seconds_text(total_seconds if folders else None)),
        ],
    )
    selected = selection.get("iteration", summary.get("selected_iteration"))
    columns, rows = bracket_table(list(selection.get("bracket") or []))
    chart = (
        iteration_chart(
            [
                IterationPoint(
                    index=c.index,
                    blocks_used=c.blocks_used,
                    missing_blocks=len(c.check.missing_blocks),
                    stable=c.check.stable,
                    built=c.robot.success if c.robot else None,
                )
                for c in cards
            ]
        )
        if cards
        else None
    )
    default_scene = next((i for i, c in enumerate(cards) if c.index == selected), len(cards) - 1)
    return RunPage(
        kind="run",
        header=header,
        cards=cards,
        selected=selected,
        selection_reason=selection.get("reason"),
        bracket_columns=columns,
        bracket=rows,
        chart=chart,
        scenes=scenes,
        default_scene=max(default_scene, 0),
    )
