"""What the agents accept from a model: plans wherever they are, feedback as text, A or B."""

from __future__ import annotations

from typing import Any

import pytest
from pydantic import ValidationError

from idfra.agents.llm.schemas import FeedbackAnswer, PlanAnswer, WinnerAnswer


def _block(**change: Any) -> dict[str, Any]:
    block: dict[str, Any] = {
        "name": "base",
        "shape": "cuboid",
        "dimensions": {"x": 50, "y": 50, "z": 50},
        "color": [0.2, 0.4, 0.6, 1.0],
        "position": {"x": 0, "y": 0, "z": 25},
        "yaw": 0,
    }
    block.update(change)
    return block


@pytest.mark.parametrize(
    "answer",
    [
        [_block()],
        {"blocks": [_block()]},
        {"assembly_plan": [_block()]},
        {"design": {"blocks": [_block()]}},
        {"something_else": [_block()]},
    ],
)
def test_a_plan_is_found_wherever_the_model_put_it(answer: Any) -> None:
    plan = PlanAnswer.model_validate(answer).plan(target="cube")
    assert [b.name for b in plan.blocks] == ["base"] and plan.target == "cube"


def test_a_top_level_xyz_and_a_named_colour_are_repaired() -> None:
    block = _block(x=10, y=-5, z=25, color="red")
    del block["position"]
    plan = PlanAnswer.model_validate([block]).plan()
    assert (plan.blocks[0].position.x, plan.blocks[0].position.y) == (10, -5)
    assert tuple(plan.blocks[0].color)[:3] == (1.0, 0.0, 0.0)


def test_an_empty_plan_and_an_invalid_block_are_refused_with_the_reason() -> None:
    with pytest.raises(ValidationError, match="no blocks"):
        PlanAnswer.model_validate({"blocks": []})
    with pytest.raises(ValidationError, match="shape"):
        PlanAnswer.model_validate([_block(shape="pyramid")])


def test_feedback_fields_become_text_and_suggestions_a_list() -> None:
    answer = FeedbackAnswer.model_validate(
        {
            "unavailable_blocks": ["none", "really"],
            "missing_block_impact": None,
            "resemblance": {"score": 3},
            "suggestions": "- widen the base\n* lower the neck\n",
            "extra": "kept",
        }
    )
    feedback = answer.feedback()
    assert feedback.unavailable_blocks == "none\nreally"
    assert feedback.missing_block_impact == ""
    assert feedback.resemblance == '{"score": 3}'
    assert feedback.suggestions == ["widen the base", "lower the neck"]
    assert feedback.model_dump()["extra"] == "kept"


def test_an_empty_assessment_is_refused_naming_the_fields() -> None:
    with pytest.raises(ValidationError, match="unavailable_blocks, missing_block_impact"):
        FeedbackAnswer.model_validate({})


@pytest.mark.parametrize(
    ("said", "winner"),
    [("A", "A"), ("b", "B"), ("Image A.", "A"), ("second", "B"), (1, "A"), ("2", "B")],
)
def test_the_winner_is_read_from_common_wordings(said: Any, winner: str) -> None:
    assert WinnerAnswer.model_validate({"winner": said}).winner == winner


@pytest.mark.parametrize("said", ["C", "both", True, None])
def test_a_winner_other_than_a_or_b_is_refused(said: Any) -> None:
    with pytest.raises(ValidationError):
        WinnerAnswer.model_validate({"winner": said})
