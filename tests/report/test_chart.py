"""The iteration chart's geometry: lines scaled to the axis, one mark per row and iteration."""

from __future__ import annotations

import pytest

from idfra.report.chart import IterationPoint, iteration_chart


def test_lines_rise_with_the_counts_and_marks_follow_the_flags():
    chart = iteration_chart(
        [
            IterationPoint(0, blocks_used=4, missing_blocks=0, stable=True, built=True),
            IterationPoint(1, blocks_used=8, missing_blocks=2, stable=False, built=None),
        ]
    )
    used, missing = chart.series
    assert used.points[0][0] == chart.plot_left and used.points[1][0] == chart.plot_right
    assert used.points[1][1] < used.points[0][1]  # more blocks: higher on the page
    assert missing.points[0][1] == chart.plot_bottom  # zero sits on the axis
    assert chart.y_ticks[-1][1] == "8" and chart.y_ticks[-1][0] == chart.plot_top
    assert [(m.row, m.value) for m in chart.marks] == [
        ("stable", True),
        ("built", True),
        ("stable", False),
        ("built", None),
    ]


def test_one_iteration_sits_in_the_middle():
    chart = iteration_chart([IterationPoint(0, 3, 1, None, None)])
    x = chart.series[0].points[0][0]
    assert x == (chart.plot_left + chart.plot_right) / 2


def test_two_iterations_are_drawn_at_exact_pixels():
    chart = iteration_chart(
        [
            IterationPoint(3, blocks_used=4, missing_blocks=0, stable=True, built=False),
            IterationPoint(5, blocks_used=8, missing_blocks=2, stable=None, built=True),
        ]
    )
    assert (chart.width, chart.height) == (640, 260)
    assert (chart.plot_left, chart.plot_right, chart.plot_top, chart.plot_bottom) == (
        48,
        624,
        16,
        196,
    )
    used, missing = chart.series
    assert (used.name, used.css_class, used.points) == (
        "blocks used",
        "used",
        [(48, 106), (624, 16)],
    )
    assert (missing.name, missing.css_class, missing.points) == (
        "missing blocks",
        "missing",
        [(48, 196), (624, 151)],
    )
    assert used.polyline == "48.0,106.0 624.0,16.0"
    assert chart.x_ticks == [(48, "3"), (624, "5")]
    assert chart.y_ticks == [(196, "0"), (151, "2"), (106, "4"), (61, "6"), (16, "8")]
    assert chart.row_labels == [(224, "stable"), (240, "built")]
    assert [(m.x, m.y, m.row, m.value) for m in chart.marks] == [
        (48, 224, "stable", True),
        (48, 240, "built", False),
        (624, 224, "stable", None),
        (624, 240, "built", True),
    ]


def test_three_iterations_are_spread_evenly():
    chart = iteration_chart([IterationPoint(i, 1, 0, True, True) for i in range(3)])
    assert [x for x, _ in chart.x_ticks] == [48, 336, 624]


@pytest.mark.parametrize(
    ("highest", "ticks"),
    [
        (0, ["0", "1"]),
        (6, ["0", "1", "2", "3", "4", "5", "6"]),
        (7, ["0", "2", "4", "6", "8"]),
        (12, ["0", "2", "4", "6", "8", "10", "12"]),
        (13, ["0", "5", "10", "15"]),
        (30, ["0", "5", "10", "15", "20", "25", "30"]),
        (31, ["0", "10", "20", "30", "40"]),
        (60, ["0", "10", "20", "30", "40", "50", "60"]),
        (61, ["0", "20", "40", "60", "80"]),
        (120, ["0", "20", "40", "60", "80", "100", "120"]),
        (121, ["0", "50", "100", "150"]),
        (300, ["0", "50", "100", "150", "200", "250", "300"]),
        (301, ["0", "100", "200", "300", "400"]),
    ],
)
def test_the_y_axis_has_at_most_seven_round_ticks_up_to_the_highest_count(
    highest: int, ticks: list[str]
):
    for used, missing in ((highest, 0), (0, highest)):
        chart = iteration_chart([IterationPoint(0, used, missing, None, None)])
        assert [label for _, label in chart.y_ticks] == ticks
        assert chart.y_ticks[0][0] == chart.plot_bottom and chart.y_ticks[-1][0] == chart.plot_top
