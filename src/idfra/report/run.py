"""The report of one IDfRA run directory: header, timeline, bracket, 3-D scenes, chart."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from idfra.check import CheckReport
from idfra.errors import InputError
from idfra.outcome import Event, ExecutionResult
from idfra.pipeline.run_files import RunStore, StoredIteration
from idfra.report.changes import PlanChanges, plan_changes
from idfra.report.chart import Chart, IterationPoint, iteration_chart
from idfra.report.files import ImageSources
from idfra.report.scene import scene_blocks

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
    events: list[Event]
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


def money(value: Any) -> str:
    return "-" if value is None else f"${float(value):.4f}"


def seconds_text(value: float | None) -> str:
    return "-" if value is None else f"{value:.1f} s"


def _robot(execution: ExecutionResult | None) -> Robot | None:
    if execution is None:
        return None
    return Robot(
        success=execution.success,
        blocks_placed=sum(1 for b in execution.blocks if b.placed),
        blocks_correct=execution.blocks_correct,
        blocks_total=execution.blocks_total,
        events=list(execution.events),
        wall_seconds=execution.wall_seconds,
    )


def _keyframes(stored: StoredIteration, images: ImageSources) -> list[tuple[str, str]]:
    """The build's keyframes in order, each with a caption from its file name."""
    frames = []
    for keyframe in stored.execution.keyframes if stored.execution else []:
        src = images.src(stored.file(keyframe.path.as_posix()))
        if src:
            frames.append((keyframe.path.stem.replace("_", " "), src))
    return frames


def _views(stored: StoredIteration, images: ImageSources) -> list[tuple[str, str]]:
    views = stored.execution.views if stored.execution else {}
    return [(name, src) for name, path in views.items() if (src := images.src(stored.file(path)))]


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


def _card(
    stored: StoredIteration, previous: StoredIteration | None, images: ImageSources
) -> IterationCard:
    execution = stored.execution
    feedback = stored.feedback.model_dump(mode="json") if stored.feedback else None
    return IterationCard(
        index=stored.index,
        failed=stored.meta.failed,
        render=images.src(stored.meta.render),
        keyframes=_keyframes(stored, images),
        views=_views(stored, images),
        gif=images.src(stored.file(execution.gif)) if execution and execution.gif else None,
        check=stored.check,
        robot=_robot(execution),
        feedback=feedback,
        feedback_texts=_feedback_texts(feedback),
        changes=plan_changes(previous.plan, stored.plan) if previous is not None else None,
        blocks_used=len(stored.plan.blocks),
        seconds=stored.figures.seconds.get("total"),
        cost_usd=stored.figures.cost_usd,
    )


def run_page(store: RunStore, images: ImageSources) -> RunPage:
    """Everything the run template shows, read from the run directory of ``store``."""
    config = store.read_config()
    summary = store.read_summary()
    selection = store.read_selection()
    iterations = store.read_iterations()
    if not iterations and summary is None:
        raise InputError(f"{store.root}: an idfra run directory with no complete iteration")
    cards: list[IterationCard] = []
    scenes: list[dict[str, Any]] = []
    previous: StoredIteration | None = None
    for stored in iterations:
        cards.append(_card(stored, previous, images))
        blocks = scene_blocks(stored.plan, stored.check)
        scenes.append({"label": f"iteration {stored.index}", "blocks": blocks})
        previous = stored
    described = summary or config
    target = described.target if described else "?"
    model = described.model if described else None
    total_seconds = sum(c.seconds or 0.0 for c in cards)
    header = Header(
        title=f"IDfRA run: {target}",
        fields=[
            ("Target", target),
            ("Block set", described.blockset if described else "?"),
            ("Agent", described.agent if described else "?"),
            ("Model", model if model else "none (offline)"),
            ("Seed", str(described.seed) if described else "?"),
            ("Iterations", f"{len(cards)} of {config.iterations if config else len(cards)}"),
            ("Model calls", str(summary.usage.calls if summary else 0)),
            ("Cost", money(summary.usage.cost_usd if summary else None)),
            ("Time", seconds_text(total_seconds if cards else None)),
        ],
    )
    selected = (
        selection.iteration
        if selection is not None
        else (summary.selected_iteration if summary else None)
    )
    columns, rows = bracket_table(list(selection.bracket) if selection else [])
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
        selection_reason=selection.reason if selection else None,
        bracket_columns=columns,
        bracket=rows,
        chart=chart,
        scenes=scenes,
        default_scene=max(default_scene, 0),
    )
