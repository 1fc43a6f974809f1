"""Fig. 5 scores on hand-made run records with known outcomes."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment.results.fig5 import (
    IterationFacts,
    ManualJudge,
    RulesJudge,
    better_or_equal,
    cumulative_scores,
    fig5,
    read_facts,
    write_fig5,
)
from tests.experiment.helpers import idfra_run

# (missing blocks, check stable, robot built it) per iteration
OUTCOMES = [
    (0, True, True),  # 0 good
    (1, True, True),  # 1 misses a block: loses to every complete design
    (0, True, False),  # 2 the robot's build failed: unstable
    (0, False, True),  # 3 the check says unstable
    (0, True, True),  # 4 good again
]


def test_missing_blocks_lose_then_unstable_loses_then_rules_call_it_equal(tmp_path: Path):
    facts = read_facts(idfra_run(tmp_path / "run", "giraffe", "giraffe", OUTCOMES))
    assert [f.stable for f in facts] == [True, True, False, False, True]
    scores = cumulative_scores("giraffe", 0, facts, RulesJudge())
    # 1 vs 0: missing loses -> 0
    # 2 vs 0: unstable loses -> 0; 2 vs 1: complete beats missing -> 1
    # 3 vs 0: 0; vs 1: 1; vs 2: both unstable, equal -> 1
    # 4 vs 0: equal 1; vs 1: 1; vs 2: stable beats unstable 1; vs 3: 1
    assert scores == [0, 1, 2, 4]


def test_both_missing_blocks_go_on_to_stability(tmp_path: Path):
    facts = [IterationFacts(0, 2, True), IterationFacts(1, 1, False), IterationFacts(2, 3, True)]
    assert cumulative_scores("x", 0, facts, RulesJudge()) == [0, 2]


def test_manual_verdicts_decide_ties_and_a_missing_verdict_is_bad_input(tmp_path: Path):
    verdicts = tmp_path / "verdicts.csv"
    verdicts.write_text("target,run,i,j,winner\nGiraffe,0,0,1,0\ngiraffe,0,2,0,equal\n")
    facts = [IterationFacts(i, 0, True) for i in range(3)]
    judge = ManualJudge(verdicts)
    with pytest.raises(InputError, match=r"no verdict for 'giraffe' run 0, iterations 1 and 2"):
        cumulative_scores("giraffe", 0, facts, judge)
    verdicts.write_text(verdicts.read_text() + "giraffe,0,1,2,2\n")
    # 1 vs 0: 0 won -> 0; 2 vs 0: equal -> 1; 2 vs 1: 2 won -> 1
    assert cumulative_scores("giraffe", 0, facts, ManualJudge(verdicts)) == [0, 2]
    verdicts.write_text("target,run,i,j,winner\ngiraffe,0,0,1,7\n")
    with pytest.raises(InputError, match=r"verdicts\.csv:2: winner must be 0, 1 or equal"):
        ManualJudge(verdicts)


def test_mean_and_std_are_across_targets_after_averaging_runs(tmp_path: Path):
    series = {("a", 0): [1, 2], ("a", 1): [1, 0], ("b", 0): [0, 3]}
    figure = fig5(series)
    assert figure.per_target == {"a": [1.0, 1.0], "b": [0.0, 3.0]}
    assert figure.iterations == [1, 2]
    assert figure.mean == [0.5, 2.0] and figure.std == [0.5, 1.0]
    write_fig5(figure, tmp_path)
    assert (tmp_path / "fig5.csv").read_text().splitlines() == [
        "target,run,iteration,score",
        "a,0,1,1",
        "a,0,2,2",
        "a,1,1,1",
        "a,1,2,0",
        "b,0,1,0",
        "b,0,2,3",
    ]
    assert (tmp_path / "fig5.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_better_or_equal_decides_by_blocks_then_stability_then_the_verdict():
    good, missing = IterationFacts(1, 0, True), IterationFacts(0, 2, True)
    shaky = IterationFacts(0, 0, False)
    assert better_or_equal(good, missing) == 1 and better_or_equal(missing, good) == 0
    assert better_or_equal(good, shaky) == 1 and better_or_equal(shaky, good) == 0
    assert better_or_equal(good, IterationFacts(0, 0, True)) is None
    assert better_or_equal(good, IterationFacts(0, 0, True), "earlier") == 0
    assert better_or_equal(good, IterationFacts(0, 0, True), "later") == 1
    assert better_or_equal(good, IterationFacts(0, 0, True), "equal") == 1


def test_series_are_cut_to_the_shortest_and_no_series_is_an_empty_figure(tmp_path: Path):
    figure = fig5({("a", 0): [1, 2, 3], ("b", 0): [2]})
    assert figure.iterations == [1]
    assert figure.per_target == {"a": [1.0], "b": [2.0]}
    assert figure.mean == [1.5] and figure.std == [0.5]
    assert figure.summary() == {"iterations": [1], "mean": [1.5], "std": [0.5]}
    third = fig5({("a", 0): [1], ("a", 1): [0], ("a", 2): [0]})
    assert third.per_target == {"a": [0.3333]} and third.mean == [0.3333]
    empty = fig5({})
    assert (empty.iterations, empty.per_target, empty.mean, empty.std) == ([], {}, [], [])
    write_fig5(empty, tmp_path)
    assert (tmp_path / "fig5.csv").read_text() == "target,run,iteration,score\n"
    assert (tmp_path / "fig5.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_manual_verdicts_read_equal_words_and_either_index_in_any_case(tmp_path: Path):
    verdicts = tmp_path / "v.csv"
    verdicts.write_text(
        "target,run,i,j,winner\n"
        "giraffe,0,1,0, Tie \ngiraffe,0,0,2,=\ngiraffe,0,1,2,SAME\n"
        "giraffe,1,0,1,1\ngiraffe,1,2,0,0\ngiraffe,1,1,2,2\n"
    )
    judge = ManualJudge(verdicts)
    a, b, c = (IterationFacts(i, 0, True) for i in range(3))
    assert [judge.verdict("Giraffe", 0, x, y) for x, y in ((b, a), (c, a), (c, b))] == [
        "equal",
        "equal",
        "equal",
    ]
    assert [judge.verdict("giraffe", 1, x, y) for x, y in ((b, a), (c, a), (c, b))] == [
        "later",
        "earlier",
        "later",
    ]
    assert cumulative_scores("giraffe", 1, [a, b, c], judge) == [1, 1]


@pytest.mark.parametrize(
    ("text", "message"),
    [
        (
            "target,run,i,winner\ngiraffe,0,0,0\n",
            r"v\.csv: needs the columns target,run,i,j,winner",
        ),
        ("", r"v\.csv: needs the columns target,run,i,j,winner"),
        ("target,run,i,j,winner\ngiraffe,x,0,1,0\n", r"v\.csv:2: run, i and j must be integers"),
        ("target,run,i,j,winner\ng,0,0,1,0\ng,0,1\n", r"v\.csv:3: run, i and j must be integers"),
        ("target,run,i,j,winner\ng,0,1,2\n", r"v\.csv:2: winner must be 1, 2 or equal, got None"),
        (
            "target,run,i,j,winner\ngiraffe,0,0,1,\n",
            r"v\.csv:2: winner must be 0, 1 or equal, got ''",
        ),
    ],
)
def test_a_manual_verdicts_file_that_cannot_be_read_says_where(tmp_path: Path, text, message):
    (tmp_path / "v.csv").write_text(text)
    with pytest.raises(InputError, match=message):
        ManualJudge(tmp_path / "v.csv")


def test_a_missing_manual_verdicts_file_is_bad_input(tmp_path: Path):
    with pytest.raises(InputError, match=r"^iterations\.judge: cannot read .*nope\.csv \("):
        ManualJudge(tmp_path / "nope.csv")


def test_the_mean_and_std_across_targets_are_rounded_to_four_places(tmp_path: Path):
    figure = fig5({("a", 0): [1], ("a", 1): [0], ("a", 2): [0], ("b", 0): [0]})
    assert figure.per_target == {"a": [0.3333], "b": [0.0]}
    assert figure.mean == [0.1666] and figure.std == [0.1666]  # 0.16665 at four places
    write_fig5(figure, tmp_path)
    assert (tmp_path / "fig5.csv").read_bytes() == (
        b"target,run,iteration,score\na,0,1,1\na,1,1,0\na,2,1,0\nb,0,1,0\n"
    )


def test_the_judge_is_asked_only_where_blocks_and_stability_do_not_decide(tmp_path: Path):
    verdicts = tmp_path / "v.csv"
    verdicts.write_text("target,run,i,j,winner\n")  # no verdict at all
    facts = [IterationFacts(0, 1, True), IterationFacts(1, 0, True), IterationFacts(2, 0, False)]
    assert cumulative_scores("giraffe", 0, facts, ManualJudge(verdicts)) == [1, 1]
