"""The dry-run estimate follows the paper's call counts and prices."""

from __future__ import annotations

import pytest

from idfra.experiment import estimate, parse_spec
from idfra.experiment.estimate import TOKENS_JUDGE_CALL


def test_calls_per_iteration_and_candidate_follow_the_pipelines():
    spec = parse_spec(
        {
            "targets": ["giraffe", "house"],
            "runs": 3,
            "idfra": {"iterations": 10},
            "bloxnet": {"candidates": 10, "corrections": 2},
            "recognition": {"n": [5, 10], "trials": 3},
            "iterations": {"judge": "vlm"},
        }
    )
    found = estimate(spec, evaluator=True)
    calls = {line.what: line.calls for line in found.lines}
    runs = 2 * 3
    assert calls == {
        "idfra design and replan": runs * (4 + 3 * 9),
        "idfra judge": runs * 10,
        "idfra selector": runs * 9 * 2,
        "bloxnet design": runs * 10 * 4,
        "bloxnet correction (at most)": runs * 10 * 2,
        "bloxnet rating": runs * 10 * 2,
        "table I ranking": 2 * runs * 2 * 3,
        "fig. 5 vlm judge": runs * 45 * 2,
    }
    judge = next(line for line in found.lines if line.what == "idfra judge")
    assert judge.input_tokens == runs * 10 * TOKENS_JUDGE_CALL[0]
    # gpt-4o: $2.50 in, $10.00 out per 1M tokens
    assert judge.cost_usd == pytest.approx(
        (judge.input_tokens * 2.5 + judge.output_tokens * 10.0) / 1e6, abs=1e-4
    )
    assert found.tasks == 2 * 2 * 3 and found.calls == sum(calls.values())


def test_offline_agents_cost_nothing_and_no_evaluator_means_no_ranking_calls():
    spec = parse_spec({"targets": ["giraffe"], "agent": "offline"})
    assert estimate(spec, evaluator=False).calls == 0
    assert {line.what for line in estimate(spec, evaluator=True).lines} == {"table I ranking"}


def test_a_model_without_a_price_is_named_once_and_the_priced_lines_still_cost():
    spec = parse_spec(
        {"targets": ["giraffe"], "model": "lab-model-7b", "recognition": {"model": "gpt-4o"}}
    )
    found = estimate(spec, evaluator=True)
    assert found.unknown_prices == ["lab-model-7b"]
    costs = {line.what: line.cost_usd for line in found.lines}
    assert {what for what, cost in costs.items() if cost > 0} == {"table I ranking"}
    ranking = next(line for line in found.lines if line.what == "table I ranking")
    assert ranking.output_tokens == ranking.calls * 120  # one render, N names: 120 out
