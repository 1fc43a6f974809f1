"""The offline Judge: feedback from facts, and resemblance as a plainly labelled shape score."""

from __future__ import annotations

from idfra.agents.base import Context, IterationRecord
from idfra.agents.offline import OfflineJudge
from idfra.agents.offline.diagnosis import UNSTABLE, diagnose, parse_suggestion
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import parse_plan
from tests.agents.builds import build_of, outcome
from tests.agents.offline.blocksets import cuboids
from tests.plans import cuboid

GIRAFFE = load_blockset("giraffe")


def record_of(blocks, build=None) -> IterationRecord:
    plan = parse_plan({"target": "giraffe", "blocks": blocks}, source="test")
    return IterationRecord(index=0, plan=plan, check=check_plan(plan, GIRAFFE).report, build=build)


def seven_cubes() -> list[dict]:
    return [cuboid(-90 + 30 * k, 0, None, (25, 25, 25), name=f"cube {k + 1}") for k in range(7)]


def test_seventh_cube_is_reported_missing_by_name():
    feedback = OfflineJudge().judge(Context("giraffe", GIRAFFE), record_of(seven_cubes()))
    assert "25x25x25-cuboid_7" in feedback.unavailable_blocks
    assert "step 7" in feedback.unavailable_blocks
    assert any(s.startswith("substitute step 7") for s in feedback.suggestions)


def test_resemblance_says_plainly_it_is_a_rule_based_proxy():
    feedback = OfflineJudge().judge(Context("giraffe", GIRAFFE), record_of(seven_cubes()[:2]))
    text = feedback.resemblance.lower()
    assert "not a judgement of looks" in text and "rule-based proxy" in text
    # two cubes named for no part of a giraffe: nothing of the shape is there
    assert feedback.model_extra["shape_score"] == 0.0
    assert feedback.model_extra["shape_breakdown"]["unmatched_blocks"] == ["cube 1", "cube 2"]
    assert "add the legs: no block of the plan is named for it" in feedback.suggestions


def test_blocks_that_moved_in_the_build_are_reported():
    blocks = [
        cuboid(0, 0, None, (25, 25, 50), name="neck"),
        cuboid(50, 0, None, (25, 25, 25), name="head"),
    ]
    build = build_of(
        outcome(0, "neck", (0, 0, 25), (0, 0, 25.2), instance="25x25x50-cuboid_1"),
        outcome(
            1, "head", (50, 0, 12.5), (70, 0, 12.5), turned_rad=1.2, instance="25x25x25-cuboid_1"
        ),
        events=[{"type": "knocked_over", "block": 1, "detail": "turned 1.2 rad"}],
    )
    feedback = OfflineJudge().judge(Context("giraffe", GIRAFFE), record_of(blocks, build))
    steadies = [s for s in feedback.suggestions if parse_suggestion(s) == ("steady", 1)]
    assert steadies and "fell over" in steadies[0]
    assert any(i["kind"] == "event" and i["index"] == 1 for i in feedback.issues)


def test_geometry_problems_and_unused_types_are_reported():
    blocks = [
        cuboid(0, 0, 0, (90, 70, 20), name="body"),
        cuboid(0, 0, 80, (25, 25, 25), name="head"),
    ]
    feedback = OfflineJudge().judge(Context("giraffe", GIRAFFE), record_of(blocks))
    assert any(s.startswith("reseat step 2 (head)") for s in feedback.suggestions)
    assert any("25x25x50-cuboid" in u for u in feedback.unused_block_types)


def test_a_sound_plan_is_told_to_keep_its_structure():
    blocks = [cuboid(0, 0, None, (90, 70, 20), name="body")]
    feedback = OfflineJudge().judge(Context("giraffe", GIRAFFE), record_of(blocks))
    assert feedback.unavailable_blocks.startswith("None")
    assert feedback.suggestions[0].startswith("keep the structure")


def test_a_block_that_turned_to_wedge_in_the_check_is_told_to_be_steadied():
    blockset = cuboids(cube=(25, 25, 25, 2), post=(25, 25, 40, 1))

    def leaning(offset: float) -> IterationRecord:
        blocks = [
            cuboid(0, 0, 12.5, (25, 25, 25), name="base"),
            cuboid(offset + 25, 0, 20, (25, 25, 40), name="post"),
            cuboid(offset, 0, 37.5, (25, 25, 25), name="top"),
        ]
        plan = parse_plan({"target": "t", "blocks": blocks}, source="test")
        return IterationRecord(
            index=0, plan=plan, check=check_plan(plan, blockset).report, build=None
        )

    held = leaning(17.0)
    assert [b.left_its_place for b in held.check.blocks] == [False, False, False]
    assert [i for i in diagnose(held, blockset) if i.kind == UNSTABLE] == []
    wedged = leaning(18.0)  # turns 5.2° and moves 0.6 mm: within 10 mm, beyond 0.01 rad
    assert [b.left_its_place for b in wedged.check.blocks] == [False, False, True]
    unstable = [i for i in diagnose(wedged, blockset) if i.kind == UNSTABLE]
    assert [(i.index, i.detail) for i in unstable] == [
        (2, "turned 5.2° and moved 0.6 mm under gravity")
    ]
