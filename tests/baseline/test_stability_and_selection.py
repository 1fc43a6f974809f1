"""The prefix stability check names the first block to fall; selection is stable-first."""

from __future__ import annotations

from idfra.agents.base import Context
from idfra.agents.offline import PhysicalScore
from idfra.baseline import BloxNet, Contender, OfflineCorrector, first_unstable, select_best
from idfra.blocks import load_blockset
from idfra.plan import parse_plan
from tests.pipeline.test_run_llm import giraffe_blocks

SCORE = PhysicalScore(no_missing=True, stable=True, robot_success=True, blocks_used=6)


def test_neck_past_the_body_edge_is_the_first_block_to_fall():
    blocks = giraffe_blocks(with_z=False)
    blocks[5]["position"]["x"] = 50
    fell = first_unstable(parse_plan(blocks, source="test"))
    assert fell is not None and fell.index == fell.placed_index == 5
    assert fell.name == "long neck" and fell.displacement_mm > 10 and fell.moved_mm[2] < 0


def test_a_standing_giraffe_has_no_unstable_block():
    assert first_unstable(parse_plan(giraffe_blocks(with_z=False), source="test")) is None


def test_stable_beats_a_better_rating_and_ties_go_to_the_earlier():
    choice = select_best(
        [
            Contender(0, stable=False, rating=5, score=SCORE),
            Contender(1, stable=True, rating=4, score=SCORE),
            Contender(2, stable=True, rating=4, score=SCORE),
        ]
    )
    assert choice.index == 1 and "shared by candidates [1, 2]" in choice.reason


def test_when_none_is_stable_all_compete_on_rating():
    choice = select_best(
        [Contender(0, stable=False, rating=2, score=SCORE), Contender(1, False, 3, SCORE)]
    )
    assert choice.index == 1 and "none of the 2 candidates is stable" in choice.reason


def test_offline_correction_repairs_a_falling_neck(tmp_path):
    blocks = giraffe_blocks(with_z=False)
    blocks[5]["position"]["x"] = 50
    plan = parse_plan(blocks, source="test")

    class FallingDesigner:
        def design(self, ctx):
            return plan

    run = BloxNet(
        Context("giraffe", load_blockset("giraffe")),
        designer_for=lambda k: FallingDesigner(),
        corrector=OfflineCorrector(),
        rater=None,
        root=tmp_path,
    )
    results, selected, _ = run.run(candidates=1, corrections=2)
    assert selected == 0 and results[0].stable
    assert [c["instability"]["name"] for c in results[0].corrections] == ["long neck"]
    assert (tmp_path / "candidates" / "00" / "correction_01_plan.json").is_file()


def test_an_earlier_block_knocked_over_by_the_newest_is_the_one_named():
    # a heavy slab set down against a thin pillar's foot pushes the pillar over; the slab stays
    blocks = [
        {**giraffe_blocks(with_z=True)[0], "name": "pillar",
         "dimensions": {"x": 10, "y": 10, "z": 100}, "position": {"x": 0, "y": 0, "z": 50}},
        {**giraffe_blocks(with_z=True)[0], "name": "slab",
         "dimensions": {"x": 100, "y": 100, "z": 20}, "position": {"x": 50, "y": 0, "z": 10}},
    ]  # fmt: skip
    fell = first_unstable(parse_plan(blocks, source="test"))
    assert fell is not None
    assert (fell.index, fell.name) == (0, "pillar")
    assert (fell.placed_index, fell.placed_name) == (1, "slab")
    assert fell.displacement_mm > 10
