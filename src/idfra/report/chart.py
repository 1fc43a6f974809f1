"""The per-iteration chart of a run: blocks used and missing blocks as lines, stability as
marks under them. Computed here in pixels, drawn by the template as inline SVG.
"""

from __future__ import annotations

from dataclasses import dataclass

WIDTH, HEIGHT = 640, 260
MARGIN_LEFT, MARGIN_RIGHT, MARGIN_TOP, MARGIN_BOTTOM = 48, 16, 16, 64
MARK_ROWS = ("stable", "built")  # one row of marks each, under the plot


@dataclass(frozen=True)
class IterationPoint:
    index: int
    blocks_used: int
    missing_blocks: int
    stable: bool | None
    built: bool | None


@dataclass(frozen=True)
class Series:
    name: str
    css_class: str
    points: list[tuple[float, float]]

    @property
    def polyline(self) -> str:
        return " ".join(f"{x:.1f},{y:.1f}" for x, y in self.points)


@dataclass(frozen=True)
class Mark:
    x: float
    y: float
    row: str
    value: bool | None


@dataclass(frozen=True)
class Chart:
    width: int
    height: int
    plot_left: float
    plot_right: float
    plot_top: float
    plot_bottom: float
    series: list[Series]
    marks: list[Mark]
    x_ticks: list[tuple[float, str]]
    y_ticks: list[tuple[float, str]]
    row_labels: list[tuple[float, str]]


def _y_step(top: int) -> int:
    for step in (1, 2, 5, 10, 20, 50):
        if top / step <= 6:
            return step
    return 100


def iteration_chart(points: list[IterationPoint]) -> Chart:
    """The chart for ``points`` in iteration order (at least one)."""
    left, right = MARGIN_LEFT, WIDTH - MARGIN_RIGHT
    top, bottom = MARGIN_TOP, HEIGHT - MARGIN_BOTTOM
    count = len(points)
    highest = max([1] + [max(p.blocks_used, p.missing_blocks) for p in points])
    step = _y_step(highest)
    y_max = -(-highest // step) * step

    def x_of(i: int) -> float:
        return left + (right - left) * (0.5 if count == 1 else i / (count - 1))

    def y_of(value: float) -> float:
        return bottom - (bottom - top) * value / y_max

    used = Series(
        "blocks used", "used", [(x_of(i), y_of(p.blocks_used)) for i, p in enumerate(points)]
    )
    missing = Series(
        "missing blocks",
        "missing",
        [(x_of(i), y_of(p.missing_blocks)) for i, p in enumerate(points)],
    )
    row_y = {row: bottom + 28 + 16 * n for n, row in enumerate(MARK_ROWS)}
    marks = [
        Mark(x_of(i), row_y[row], row, getattr(p, row))
        for i, p in enumerate(points)
        for row in MARK_ROWS
    ]
    return Chart(
        width=WIDTH,
        height=HEIGHT,
        plot_left=left,
        plot_right=right,
        plot_top=top,
        plot_bottom=bottom,
        series=[used, missing],
        marks=marks,
        x_ticks=[(x_of(i), str(p.index)) for i, p in enumerate(points)],
        y_ticks=[(y_of(v), str(v)) for v in range(0, y_max + 1, step)],
        row_labels=[(y, row) for row, y in row_y.items()],
    )
