"""Edges of lessons: the words and keys of placements at their thresholds (a column at exactly
1.5 times its width, a margin of exactly 5 mm, two supports, nothing below, sizes to a tenth, yaw
buckets), build outcomes that lack a field or come after a good one, an event past the plan's
last block, and a lesson's JSON."""

from __future__ import annotations

import sqlite3
import time
from pathlib import Path
from types import SimpleNamespace

from idfra.lessons import LessonStore, observe, placements
from idfra.lessons.patterns import KNOCKED, TOPPLED
from tests.agents.builds import outcome
from tests.lessons.test_pattern_values import GIRAFFE, column_on_slab, cuboid, plan_of


def test_placement_words_and_keys_at_their_thresholds():
    floating = {**cuboid("b", (25, 25, 50)), "position": {"x": 200, "y": 0, "z": 300}}
    plan = plan_of(
        cuboid("l", (20, 20, 30), x=-30),  # exactly 1.5 times as tall as wide: a column
        cuboid("r", (25, 25, 30), x=30),
        cuboid("top", (90, 30, 10)),  # on both
        cuboid("s", (40, 40, 20), x=200, y=200),
        cuboid("t", (10, 10, 10), x=213, y=200),  # 7 mm inside the edge: margin 5, not near it
        floating,
        cuboid("odd", (12.34, 25.67, 30.06), x=-200),
        cuboid("near", (25, 26, 30), x=-200, y=200, yaw=30),  # 1 mm off square: the yaw counts
        cuboid("turned", (25, 50, 30), x=-200, y=-200, yaw=112.5),  # 22.5 past 90: 30
    )
    assert [(p.key, p.text) for p in placements(plan)] == [
        ("20x20x30|yaw 0|on table", "a 20x20x30 column standing on the table"),
        ("25x25x30|yaw 0|on table", "a 25x25x30 block standing on the table"),
        ("30x90x10|yaw 0|on 20x20x30+25x25x30|margin 10",
         "a 30x90x10 slab standing on a 20x20x30 column and a 25x25x30 block"),
        ("40x40x20|yaw 0|on table", "a 40x40x20 slab standing on the table"),
        ("10x10x10|yaw 0|on 40x40x20|margin 5", "a 10x10x10 block standing on a 40x40x20 slab"),
        ("25x25x50|yaw 0|on nothing", "a 25x25x50 column standing on nothing"),
        ("12.3x25.7x30.1|yaw 0|on table", "a 12.3x25.7x30.1 block standing on the table"),
        ("25x26x30|yaw 30|on table",
         "a 25x26x30 block at a yaw of 30° standing on the table"),
        ("25x50x30|yaw 30|on table",
         "a 25x50x30 block at a yaw of 30° standing on the table"),
    ]  # fmt: skip


def test_outcomes_lacking_a_field_or_after_a_good_one():
    plan = column_on_slab()
    fine = outcome(0, "body", (0, 0, 10), (0, 0, 10))
    fell = outcome(1, "neck", (30, 0, 45), (60, 0, 5), turned_rad=1.5)
    seen = observe(plan, GIRAFFE, run="r", iteration=0, outcomes=[fine, fell])
    assert [(o.kind, o.evidence.block, o.evidence.event) for o in seen] == [(TOPPLED, 1, "toppled")]
    # no "ok": taken as built; no index or no error: nothing to say; no tilt: knocked, not toppled
    odd = [
        SimpleNamespace(index=1, error_mm=50.0, orientation_error_rad=1.5),
        SimpleNamespace(error_mm=50.0, ok=False),
        SimpleNamespace(index=1, ok=False, orientation_error_rad=1.5),
        SimpleNamespace(index=1, error_mm=50.0, ok=False),
    ]
    seen = observe(plan, GIRAFFE, run="r", iteration=0, outcomes=odd)
    assert [(o.kind, o.evidence.event, o.text) for o in seen] == [
        (KNOCKED, "moved", "a 25x25x50 column standing on a 70x90x20 slab ended 50 mm off its "
         "place in the robot's build"),
    ]  # fmt: skip


def test_an_event_on_the_step_after_the_last_block_is_no_lesson():
    events = [{"type": "knock", "block": 2}, {"type": "knock", "block": 1}]  # 2 blocks: 0 and 1
    seen = observe(column_on_slab(), GIRAFFE, run="r", iteration=0, events=events)
    assert [o.evidence.block for o in seen] == [1]


def test_a_lessons_json_has_each_field_once_with_its_evidence_as_a_list(tmp_path: Path):
    events = [{"type": "knock", "block": 1}]
    with LessonStore(tmp_path / "l.sqlite") as store:
        assert store.record([]) == 0  # nothing seen: nothing counted
        store.record(observe(column_on_slab(), GIRAFFE, run="r", iteration=4, events=events))
        time.sleep(0.01)
        store.record(observe(column_on_slab(), GIRAFFE, run="r", iteration=5, events=events))
        [bare] = store.lessons()
        [lesson] = store.lessons(evidence=True)
    assert bare.evidence == () and len(lesson.evidence) == 2
    data = lesson.to_json()
    assert sorted(data) == sorted(
        ["id", "key", "kind", "text", "placement", "block_types", "count", "first_seen",
         "last_seen", "blocksets", "evidence"]
    )  # fmt: skip
    neck = "25x25x50|yaw 0|on 70x90x20|margin 15"
    assert (data["key"], data["kind"], data["placement"], data["count"]) == (
        f"event knock|{neck}",
        "event",
        neck,
        2,
    )
    assert data["text"].endswith("caused 'knock' during placement")
    assert data["first_seen"] < data["last_seen"]
    assert data["blocksets"] == ["giraffe"] and isinstance(data["block_types"], list)
    assert isinstance(data["evidence"], list)
    assert [{k: v for k, v in proof.items() if k != "seen"} for proof in data["evidence"]] == [
        {"blockset": "giraffe", "run": "r", "iteration": i, "block": 1, "block_name": "neck",
         "event": "knock"}
        for i in (4, 5)
    ]  # fmt: skip


def test_a_record_the_database_refuses_is_warned_about_and_counts_nothing(tmp_path: Path):
    path = tmp_path / "l.sqlite"
    warnings: list[str] = []
    events = [{"type": "knock", "block": 1}]
    with LessonStore(path, warn=warnings.append) as store:
        other = sqlite3.connect(path, isolation_level=None)
        other.execute("DROP TABLE evidence")
        other.execute("DROP TABLE lessons")
        other.close()
        seen = observe(column_on_slab(), GIRAFFE, run="r", iteration=0, events=events)
        assert store.record(seen) == 0
    assert warnings == [f"{path}: lessons not saved (no such table: lessons)"]
