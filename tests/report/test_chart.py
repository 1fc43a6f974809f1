"""The iteration chart's geometry: lines scaled to the axis, one mark per row and iteration."""

from __future__ import annotations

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
