"""Failure patterns word for word: sizes, yaw buckets, nouns, support margins, and which
build outcome becomes which kind of lesson (both sides of each threshold)."""

from __future__ import annotations

import pytest

from idfra.blocks import load_blockset
from idfra.lessons import observe, placements
from idfra.lessons.patterns import (
    EVENT,
    KNOCKED,
    TOPPLED,
    UNSTABLE,
    describe_block,
    size_as_placed,
    type_label,
    yaw_bucket,
)
from idfra.plan import AssemblyPlan
from tests.agents.builds import outcome


def cuboid(name: str, dims: tuple, x: float = 0.0, y: float = 0.0, yaw: float = 0.0) -> dict:
    return {"name": name, "shape": "cuboid", "dimensions": dict(zip("xyz", dims, strict=True)),
            "position": {"x": x, "y": y}, "yaw": yaw}  # fmt: skip


def cylinder(name: str, radius: float, height: float, x: float = 0.0) -> dict:
    dimensions = {"radius": radius, "height": height}
    return {
        "name": name,
        "shape": "cylinder",
        "dimensions": dimensions,
        "position": {"x": x, "y": 0},
    }


def plan_of(*blocks: dict) -> AssemblyPlan:
    return AssemblyPlan.model_validate({"blocks": list(blocks)})


def one(block: dict):
    return plan_of(block).blocks[0]


def test_a_type_is_named_by_its_sorted_sides_and_a_placement_by_its_horizontal_ones():
    assert type_label((50, 25, 25.04), "cuboid") == "25x25x50-cuboid"
    assert type_label((30, 30, 12.5), "cylinder") == "12.5x30x30-cylinder"
    assert size_as_placed(one(cuboid("p", (70, 90, 20)))) == "70x90x20"
    assert size_as_placed(one(cuboid("p", (90, 70, 20)))) == "70x90x20"


@pytest.mark.parametrize(
    ("yaw", "bucket"),
    [(0, 0), (7, 0), (8, 15), (45, 45), (90, 0), (100, 15), (-30, 60), (83, 0), (82, 75)],
)
def test_a_plank_yaw_goes_to_the_nearest_15_degrees_modulo_90(yaw, bucket):
    assert yaw_bucket(one(cuboid("p", (100, 20, 20), yaw=yaw))) == bucket


def test_square_tops_and_cylinders_have_no_yaw():
    assert yaw_bucket(one(cuboid("c", (25, 25, 50), yaw=45))) == 0
    assert yaw_bucket(one(cylinder("c", 15, 30) | {"yaw": 45})) == 0


@pytest.mark.parametrize(
    ("block", "words"),
    [
        (cuboid("b", (25, 25, 50)), "a 25x25x50 column"),  # 1.5 x its widest side
        (cuboid("b", (25, 25, 37)), "a 25x25x37 block"),  # just under 1.5 x
        (cuboid("b", (50, 50, 30)), "a 50x50x30 slab"),  # 0.6 x its narrowest side
        (cuboid("b", (50, 50, 31)), "a 50x50x31 block"),
        (cuboid("b", (100, 40, 30)), "a 40x100x30 plank"),  # 2.5 x as long as wide
        (cuboid("b", (99, 40, 30)), "a 40x99x30 block"),
        (cuboid("b", (100, 40, 30), yaw=30), "a 40x100x30 plank at a yaw of 30°"),
        (cylinder("c", 25, 29), "a 50x50x29 disc"),  # under 0.6 x its diameter
        (cylinder("c", 25, 30), "a 50x50x30 cylinder"),
    ],
)
def test_block_words_name_its_size_and_kind(block, words):
    assert describe_block(one(block)) == words


def test_what_each_block_stands_on_is_part_of_its_pattern():
    plan = plan_of(
        cuboid("body", (90, 70, 20)),
        cuboid("neck", (25, 25, 50), x=30),  # 15 mm inside the body's edge
        cuboid("head", (25, 25, 25), x=30),  # on the neck, centred: 12.5 mm inside
    )
    where = placements(plan)
    assert [p.key for p in where] == [
        "70x90x20|yaw 0|on table",
        "25x25x50|yaw 0|on 70x90x20|margin 15",
        "25x25x25|yaw 0|on 25x25x50|margin 10",
    ]
    assert [p.text for p in where] == [
        "a 70x90x20 slab standing on the table",
        "a 25x25x50 column standing on a 70x90x20 slab",
        "a 25x25x25 block standing on a 25x25x50 column",
    ]
    assert where[1].block_types == ("20x70x90-cuboid", "25x25x50-cuboid")
    assert where[0].block_types == ("20x70x90-cuboid",)


def test_a_block_on_two_supports_names_both_and_its_margin_is_capped_at_20_mm():
    plan = plan_of(
        cuboid("left", (25, 25, 25), x=-40),
        cuboid("right", (25, 25, 50), x=40, y=0),
        cuboid("bridge", (150, 60, 20), x=0),
    )
    bridge = placements(plan)[2]
    # left is 25 high, right 50: the bridge rests on the right post only
    assert bridge.key == "60x150x20|yaw 0|on 25x25x50|margin 0"
    assert bridge.text == "a 60x150x20 slab standing on a 25x25x50 column near its edge"
    level = plan_of(
        cuboid("left", (60, 60, 25), x=-40),
        cuboid("right", (60, 60, 25), x=40),
        cuboid("bridge", (100, 40, 20), x=0),
    )
    both = placements(level)[2]
    assert both.key == "40x100x20|yaw 0|on 60x60x25+60x60x25|margin 20"
    assert both.text == "a 40x100x20 slab standing on a 60x60x25 slab"


def test_the_margin_counts_in_5_mm_steps():
    def margin(x: float) -> str:
        plan = plan_of(cuboid("base", (90, 70, 20)), cuboid("top", (20, 20, 20), x=x))
        return placements(plan)[1].key.rsplit(" ", 1)[1]

    # the base's edge is at x = 45: a centre at 36 is 9 mm inside, at 35 it is 10 mm
    assert [margin(x) for x in (36, 35, 31, 30, 0)] == ["5", "10", "10", "15", "20"]
    assert (
        "near its edge"
        in placements(plan_of(cuboid("base", (90, 70, 20)), cuboid("top", (20, 20, 20), x=41)))[
            1
        ].text
    )


GIRAFFE = load_blockset("giraffe")


def column_on_slab() -> AssemblyPlan:
    return plan_of(cuboid("body", (90, 70, 20)), cuboid("neck", (25, 25, 50), x=30))


NECK_KEY = "25x25x50|yaw 0|on 70x90x20|margin 15"


def test_a_drift_over_10_mm_in_the_check_is_an_unstable_lesson_and_10_mm_is_not():
    seen = observe(column_on_slab(), GIRAFFE, run="r", iteration=3, drifts_mm=[10.0, 10.5])
    assert [(o.kind, o.key) for o in seen] == [(UNSTABLE, f"unstable|{NECK_KEY}")]
    (lesson,) = seen
    assert lesson.text == (
        "a 25x25x50 column standing on a 70x90x20 slab moved under gravity in the stability check"
    )
    assert lesson.placement == NECK_KEY
    assert (lesson.evidence.run, lesson.evidence.iteration, lesson.evidence.block) == ("r", 3, 1)
    assert (lesson.evidence.block_name, lesson.evidence.event) == ("neck", "unstable")
    assert observe(column_on_slab(), GIRAFFE, run="r", iteration=0, drifts_mm=[None, 3.0]) == []


def test_a_turned_block_toppled_and_one_off_its_place_was_knocked():
    plan = column_on_slab()
    toppled = outcome(1, "neck", (30, 0, 45), (45, 0, 12.5), turned_rad=0.11)
    (lesson,) = observe(plan, GIRAFFE, run="r", iteration=0, outcomes=[toppled])
    assert (lesson.kind, lesson.key) == (TOPPLED, f"toppled|{NECK_KEY}")
    assert lesson.text.endswith("slab toppled during the robot's build")
    knocked = outcome(1, "neck", (30, 0, 45), (30, 14, 45), turned_rad=0.1)
    (lesson,) = observe(plan, GIRAFFE, run="r", iteration=0, outcomes=[knocked])
    assert (lesson.kind, lesson.key) == (KNOCKED, f"knocked|{NECK_KEY}")
    assert lesson.text.endswith("slab ended 14 mm off its place in the robot's build")
    assert lesson.evidence.event == "moved"
    fine = outcome(1, "neck", (30, 0, 45), (30, 2, 45))
    assert observe(plan, GIRAFFE, run="r", iteration=0, outcomes=[fine]) == []


def test_executor_events_on_a_block_are_event_lessons_keyed_by_their_type():
    events = [
        {"type": "suction_drop", "block": 1, "detail": "lost it"},
        {"type": "ik_failure", "block": None},  # no block: no pattern
        {"type": "knock", "block": 7},  # no such block
        {"block": 0},  # no type
    ]
    seen = observe(column_on_slab(), GIRAFFE, run="r", iteration=0, events=events)
    assert [(o.kind, o.key, o.evidence.event) for o in seen] == [
        (EVENT, f"event suction_drop|{NECK_KEY}", "suction_drop"),
        (EVENT, "event event|70x90x20|yaw 0|on table", "event"),
    ]
    assert seen[0].text.endswith("caused 'suction drop' during placement")


def test_a_block_the_set_lacks_gives_its_set_lesson_and_no_placement_lesson():
    plan = plan_of(cuboid("body", (90, 70, 20)), cuboid("odd", (33, 33, 10), x=30))
    fell = outcome(1, "odd", (30, 0, 25), (60, 0, 5), turned_rad=1.5)
    seen = observe(plan, GIRAFFE, run="r", iteration=0, outcomes=[fell], drifts_mm=[0, 50])
    assert [(o.kind, o.key, o.placement, o.block_types) for o in seen] == [
        ("missing", "missing|set giraffe|10x33x33-cuboid", None, ("10x33x33-cuboid",)),
    ]
    assert seen[0].evidence.block == 1 and seen[0].evidence.event == "missing"
