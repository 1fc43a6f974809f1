"""The dry-run estimate follows the paper's call counts; fitted renders fill the frame."""

from __future__ import annotations

import json

import numpy as np
import pytest

from idfra.experiment import estimate, parse_spec
from idfra.experiment.estimate import TOKENS_JUDGE_CALL
from idfra.plan import parse_plan
from idfra.render import render_plan_fitted, structure_fill
from tests.experiment.helpers import CUBE, GIRAFFE_PLAN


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


@pytest.mark.parametrize("blocks", ["giraffe", "one cube"])
def test_fitted_render_fills_at_least_sixty_percent_of_the_shorter_side(blocks: str):
    if blocks == "giraffe":
        plan = parse_plan(json.loads(GIRAFFE_PLAN.read_text()), source="giraffe")
    else:
        plan = parse_plan([CUBE], source="cube")
    fitted = render_plan_fitted(plan, size=256)
    assert fitted.image.shape == (256, 256, 3)
    assert 0.6 <= fitted.fill <= 0.95


def test_structure_fill_is_the_longer_side_of_the_masked_box():
    mask = np.zeros((100, 200), dtype=bool)
    mask[10:40, 50:130] = True  # 30 rows, 80 columns
    assert structure_fill(mask) == 0.8
    assert structure_fill(np.zeros((4, 4), dtype=bool)) == 0.0
