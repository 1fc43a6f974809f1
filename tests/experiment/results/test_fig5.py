"""Fig. 5 scores on hand-made run records with known outcomes."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment.results.fig5 import (
    IterationFacts,
    ManualJudge,
    RulesJudge,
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
