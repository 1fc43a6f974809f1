"""The Wilson interval, the results object, the CSV export and the Fig. 4 plot."""

from __future__ import annotations

import csv
import io
import math
from pathlib import Path

import pytest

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
