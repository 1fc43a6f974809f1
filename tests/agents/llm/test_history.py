"""The Replanner's history: every plan with its outcome and feedback."""

from __future__ import annotations

import json

from idfra.agents.base import (
    Feedback,
)
from idfra.agents.llm.history import format_history
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    giraffe,
    plan_with_missing,
    record,
)


def test_history_lists_every_plan_with_its_outcome_and_feedback(blockset):
    feedback = Feedback(resemblance="a bench", suggestions=["add a neck"])
    history = [
        record(0, plan_with_missing(), missing=["25x25x25-cuboid_7"], feedback=feedback),
        record(1, parse_plan(giraffe(True), source="t"), stable=False),
    ]
    text = format_history(history, blockset)
    entries = json.loads(text)
    assert [e["iteration"] for e in entries] == [0, 1]
    assert entries[0]["outcome"]["missing_blocks"] == ["25x25x25-cuboid_7 (step 13)"]
    assert entries[0]["feedback"]["suggestions"] == ["add a neck"]
    assert entries[1]["outcome"]["stable_under_gravity"] is False
    assert entries[1]["plan"][4] == {
        "step": 5,
        "name": "torso_slab",
        "shape": "cuboid",
        "dimensions": {"x": 90, "y": 70, "z": 20},
        "position": {"x": 0, "y": 0, "z": 60},
        "yaw": 0,
        "color": [0.8, 0.6, 0.2, 1],
    }
