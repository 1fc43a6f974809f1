"""Edges of lessons: an event on the step just past the plan's last block is no lesson, and a
lesson's JSON has each field once, its evidence as a list of plain records."""

from __future__ import annotations

from pathlib import Path

from idfra.lessons import LessonStore, observe
from tests.lessons.test_pattern_values import GIRAFFE, column_on_slab


def test_an_event_on_the_step_after_the_last_block_is_no_lesson():
    events = [{"type": "knock", "block": 2}, {"type": "knock", "block": 1}]  # 2 blocks: 0 and 1
    seen = observe(column_on_slab(), GIRAFFE, run="r", iteration=0, events=events)
    assert [o.evidence.block for o in seen] == [1]


def test_a_lessons_json_has_each_field_once_with_its_evidence_as_a_list(tmp_path: Path):
    events = [{"type": "knock", "block": 1}]
    with LessonStore(tmp_path / "l.sqlite") as store:
        store.record(observe(column_on_slab(), GIRAFFE, run="r", iteration=4, events=events))
        [lesson] = store.lessons(evidence=True)
    data = lesson.to_json()
    assert sorted(data) == sorted(
        ["id", "key", "kind", "text", "placement", "block_types", "count", "first_seen",
         "last_seen", "blocksets", "evidence"]
    )  # fmt: skip
    assert data["blocksets"] == ["giraffe"] and isinstance(data["block_types"], list)
    [proof] = data["evidence"]
    assert isinstance(data["evidence"], list)
    assert {k: v for k, v in proof.items() if k != "seen"} == {
        "blockset": "giraffe",
        "run": "r",
        "iteration": 4,
        "block": 1,
        "block_name": "neck",
        "event": "knock",
    }
