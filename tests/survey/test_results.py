"""The Wilson interval, the results object, the CSV export and the Fig. 4 plot."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path
from typing import Any

import pytest
from PIL import Image

from idfra.survey import (
    SurveyDatabase,
    load_pairs,
    plot_results,
    survey_results,
    votes_csv,
    wilson_interval,
)


@pytest.mark.parametrize(
    ("wins", "total", "low", "high"),
    [
        (5, 10, 0.2366, 0.7634),
        (0, 10, 0.0, 0.2775),
        (10, 10, 0.7225, 1.0),
    ],
)
def test_wilson_interval_matches_published_values(wins, total, low, high):
    got = wilson_interval(wins, total)
    assert got == pytest.approx((low, high), abs=5e-5)


def test_wilson_bounds_are_where_the_score_test_just_rejects():
    wins, total, z = 813, 1500, 1.959963984540054
    p_hat = wins / total
    for bound in wilson_interval(wins, total):
        score = abs(p_hat - bound) / math.sqrt(bound * (1 - bound) / total)
        assert score == pytest.approx(z, rel=1e-9)


def test_wilson_interval_of_no_votes_is_everything():
    assert wilson_interval(0, 0) == (0.0, 1.0)


def test_results_count_votes_per_target_and_overall(pairs_file: Path, tmp_path: Path):
    db = SurveyDatabase(tmp_path / "v.sqlite")
    try:
        db.register_pairs(load_pairs(pairs_file).pairs)
        people = [db.add_participant()[0] for _ in range(3)]
        for person, method in zip(people, ["idfra", "idfra", "bloxnet"], strict=True):
            db.add_vote(person, "giraffe-0", "left", False, method)
        db.add_vote(people[0], "house-1", "right", True, "bloxnet")
        results = survey_results(db)
        text = votes_csv(db.votes())
    finally:
        db.close()
    assert results["total_votes"] == 4
    by_target = {t["target"]: t for t in results["targets"]}
    assert list(by_target) == ["giraffe", "house", "shark"]
    assert by_target["giraffe"]["votes"] == {"idfra": 2, "bloxnet": 1}
    assert by_target["giraffe"]["win_rate"]["idfra"]["rate"] == pytest.approx(2 / 3)
    low, high = wilson_interval(2, 3)
    assert by_target["giraffe"]["win_rate"]["idfra"]["low"] == pytest.approx(low)
    assert by_target["giraffe"]["win_rate"]["idfra"]["high"] == pytest.approx(high)
    assert by_target["shark"]["votes"] == {"idfra": 0, "bloxnet": 0}
    nothing = {"rate": 0.0, "low": 0.0, "high": 1.0}  # no vote: every rate is possible
    assert by_target["shark"]["win_rate"] == {"idfra": nothing, "bloxnet": nothing}
    assert by_target["house"]["win_rate"]["bloxnet"] == {
        "rate": 1.0, "low": pytest.approx(0.2065493, abs=1e-7), "high": 1.0
    }  # fmt: skip
    assert by_target["house"]["win_rate"]["idfra"] == {
        "rate": 0.0, "low": 0.0, "high": pytest.approx(0.7934507, abs=1e-7)
    }  # fmt: skip
    assert results["overall"]["votes"] == {"idfra": 2, "bloxnet": 2}
    assert results["overall"]["win_rate"]["bloxnet"]["rate"] == 0.5
    assert text.splitlines(keepends=True)[0] == (
        "id,participant,pair,target,choice,swapped,method,created_at\n"
    )  # a plain newline ends every row
    rows = list(csv.DictReader(io.StringIO(text)))
    assert [(r["pair"], r["choice"], r["swapped"], r["method"]) for r in rows] == [
        ("giraffe-0", "left", "0", "idfra"),
        ("giraffe-0", "left", "0", "idfra"),
        ("giraffe-0", "left", "0", "bloxnet"),
        ("house-1", "right", "1", "bloxnet"),
    ]
    plot = tmp_path / "fig4.png"
    plot_results(results, plot)
    assert plot.read_bytes().startswith(b"\x89PNG")


@pytest.fixture
def drawn(monkeypatch) -> list[Any]:
    """The axes of every chart drawn in the test, in order."""
    import matplotlib.pyplot as plt

    axes: list[Any] = []
    subplots = plt.subplots

    def recording_subplots(*args, **kwargs):
        fig, ax = subplots(*args, **kwargs)
        axes.append(ax)
        return fig, ax

    monkeypatch.setattr(plt, "subplots", recording_subplots)
    return axes


def test_the_fig4_chart_shows_each_methods_win_rate_and_interval_per_target_and_overall(
    tmp_path: Path, drawn: list[Any]
):
    rates = {"idfra": {"rate": 0.75, "low": 0.5, "high": 0.9},
             "bloxnet": {"rate": 0.25, "low": 0.1, "high": 0.5}}  # fmt: skip
    results = {
        "targets": [{"target": "giraffe", "votes": {"idfra": 3, "bloxnet": 1}, "win_rate": rates}],
        "overall": {"votes": {"idfra": 3, "bloxnet": 1}, "win_rate": rates},
    }
    plot = tmp_path / "new" / "folder" / "fig4.png"
    plot_results(results, plot)
    assert Image.open(plot).size == (720, 480)  # 6 x 4 inches at 120 dpi
    (ax,) = drawn
    bars = [[(p.get_x() + p.get_width() / 2, p.get_width(), p.get_height()) for p in c]
            for c in ax.containers if hasattr(c, "patches")]  # fmt: skip
    assert bars == [
        [pytest.approx((-0.2, 0.4, 75.0)), pytest.approx((0.8, 0.4, 75.0))],
        [pytest.approx((0.2, 0.4, 25.0)), pytest.approx((1.2, 0.4, 25.0))],
    ]
    intervals = [
        [tuple(seg[:, 1]) for seg in c.errorbar.lines[2][0].get_segments()]
        for c in ax.containers
        if hasattr(c, "patches")
    ]
    assert intervals == [[pytest.approx((50.0, 90.0))] * 2, [pytest.approx((10.0, 50.0))] * 2]
    assert [t.get_text() for t in ax.get_legend().get_texts()] == ["idfra", "bloxnet"]
    labels = ax.get_xticklabels()
    assert [t.get_text() for t in labels] == ["giraffe\n(n=4)", "overall\n(n=4)"]
    assert {t.get_rotation() for t in labels} == {45.0} and {t.get_ha() for t in labels} == {
        "right"
    }
    assert ax.get_ylim() == (0.0, 100.0)
    assert ax.get_ylabel() == "% of votes (95 % Wilson interval)"
    # the 50 % line spans the axes (x in axes coordinates); the rest are the intervals' caps
    (line,) = [ln for ln in ax.get_lines() if list(ln.get_xdata()) == [0, 1]]
    assert list(line.get_ydata()) == [50, 50]
    caps = [ln for ln in ax.get_lines() if list(ln.get_xdata()) != [0, 1]]
    assert len(caps) == 4 and {ln.get_markersize() for ln in caps} == {6.0}
    assert (line.get_color(), line.get_linewidth(), line.get_linestyle()) == ("black", 0.8, "--")


def test_the_fig4_chart_widens_with_its_rows_and_skips_a_method_a_target_lacks(
    tmp_path: Path, drawn: list[Any]
):
    both = {"idfra": {"rate": 0.5, "low": 0.2, "high": 0.8},
            "bloxnet": {"rate": 0.5, "low": 0.2, "high": 0.8}}  # fmt: skip
    only_idfra = {"idfra": {"rate": 1.0, "low": 0.3, "high": 1.0}}
    targets = [{"target": "t0", "votes": {"idfra": 1}, "win_rate": only_idfra}] + [
        {"target": f"t{i}", "votes": {"idfra": 1, "bloxnet": 1}, "win_rate": both}
        for i in range(1, 5)
    ]
    results = {
        "targets": targets,
        "overall": {"votes": {"idfra": 5, "bloxnet": 4}, "win_rate": both},
    }
    plot_results(results, tmp_path / "fig4.png")
    # six rows: 0.9 x 6 + 2 = 7.4 inches wide at 120 dpi
    assert Image.open(tmp_path / "fig4.png").size == (888, 480)
    (ax,) = drawn
    counts = [len(c.patches) for c in ax.containers if hasattr(c, "patches")]
    assert counts == [6, 5]  # Blox-Net has no bar for t0, and one for every other row
