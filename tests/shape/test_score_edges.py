"""Edges of the shape score the value tests leave open: a thin block lying flat, cubes told
from near-cubes by any side, advice for parts after a skipped one, a single free block, build
outcomes that lack a field, and spec measures and ranges at their limits."""

from __future__ import annotations

from types import SimpleNamespace

import pytest

from idfra.errors import InputError
from idfra.plan import AssemblyPlan
from idfra.shape import block_noun, fits, parse_spec, score_shape, suggestions
from idfra.shape.poses import poses_from_build
from tests.shape.test_score_values import SPEC, block_type, box, legs, seat


@pytest.mark.parametrize(
    ("extents", "ok"),
    [
        ((20, 20, 9), False),  # lying flat: its height is under half its other sides
        ((20, 20, 10), True),
    ],
)
def test_a_flat_block_is_not_small_when_its_height_is_the_thin_side(extents, ok):
    assert fits(block_type(extents), "small") is ok


@pytest.mark.parametrize("extents", [(10, 25, 25), (25, 10, 25), (25, 25, 10), (25, 25, 25.5)])
def test_a_cuboid_is_a_cube_only_when_all_three_sides_agree(extents):
    x, y, z = extents
    assert block_noun(block_type(extents), 1) == f"{x:g}x{y:g}x{z:g} block"


def spec_with_an_optional_part_first():
    return parse_spec(
        "stool",
        {
            "parts": [
                {"name": "cushion", "words": ["cushion"], "optional": True},
                {"name": "legs", "words": ["leg"], "count": [2, 4]},
                {"name": "seat", "words": ["seat"], "on": "legs"},
                {"name": "back", "words": ["back"], "on": "seat", "optional": True,
                 "add": "top", "fit": "post"},
            ]
        },
    )  # fmt: skip


def test_advice_goes_on_after_an_absent_optional_part_it_says_nothing_about():
    spec = spec_with_an_optional_part_first()
    # no cushion (optional, no advice), legs in place, the seat missing: advice for the seat
    result = score_shape(spec, legs())
    post = block_type((10, 10, 60))
    assert suggestions(result, spec, "stool", free=[(post, 2)]) == [
        "add the seat: no block of the plan is named for it",
        "2 unused 10x10x60 blocks could make the back",
    ]


def test_a_single_free_block_that_fits_is_offered():
    result = score_shape(SPEC, [*legs(), seat()])
    post = block_type((10, 10, 60))
    assert suggestions(result, SPEC, "stool", free=[(post, 1)]) == [
        "1 unused 10x10x60 block could make the back"
    ]


PLAN = AssemblyPlan.model_validate(
    {"blocks": [{"name": "body", "shape": "cuboid", "dimensions": [40, 20, 20],
                 "position": [0, 0]}]}
)  # fmt: skip


def test_an_outcome_without_a_final_pose_is_left_out_and_one_without_a_tilt_stands_upright():
    no_pose = SimpleNamespace(index=0)
    assert poses_from_build(PLAN, [no_pose]) == []
    upright = SimpleNamespace(index=0, final_mm=(1.0, 2.0, 10.0))
    [block] = poses_from_build(PLAN, [upright])
    assert block.in_place and block.centre == (1.0, 2.0, 10.0)
    assert block.extents == pytest.approx((40.0, 20.0, 20.0))


def test_a_measure_names_one_part_and_one_measure():
    raw = {
        "parts": [{"name": "seat", "words": ["seat"]}],
        "proportions": [{"of": "seat.height.x", "per": "seat.length", "range": [1, 2]}],
    }
    with pytest.raises(InputError, match=r"unknown measure 'height\.x'"):
        parse_spec("x", raw)


def test_a_range_of_one_value_is_a_range():
    raw = {
        "parts": [{"name": "seat", "words": ["seat"]}],
        "proportions": [{"of": "seat.height", "per": "seat.length", "range": [1.5, 1.5]}],
    }
    [proportion] = parse_spec("x", raw).proportions
    assert proportion.range == (1.5, 1.5)


LEGS_ONLY = parse_spec(
    "x",
    {
        "parts": [{"name": "legs", "words": ["leg"], "count": [3, 4]}],
        "proportions": [{"of": "legs.height", "per": "legs.length", "range": [1, 2]}],
    },
)


def test_part_and_proportion_scores_are_rounded_to_three_places():
    # one leg of three: 1/3; its height is 2.5 times its length: 1 - log2(2.5 / 2)
    result = score_shape(LEGS_ONLY, [box("leg", (0, 0, 12.5), (10, 10, 25))])
    [part] = result.parts
    [proportion] = result.proportions
    assert (part.score, proportion.value, proportion.score) == (0.333, 2.5, 0.678)


def test_a_proportion_of_nothing_tall_scores_0():
    result = score_shape(LEGS_ONLY, [box("leg", (0, 0, 0), (10, 10, 0))])
    [proportion] = result.proportions
    assert (proportion.value, proportion.score) == (0.0, 0.0)


def test_a_proportion_out_of_range_is_advised_after_one_in_range():
    spec = parse_spec(
        "x",
        {
            "parts": [{"name": "legs", "words": ["leg"]}],
            "proportions": [
                {"of": "legs.height", "per": "legs.length", "range": [2, 3]},
                {"of": "legs.height", "per": "legs.length", "range": [1, 2]},
            ],
        },
    )
    result = score_shape(spec, [box("leg", (0, 0, 12.5), (10, 10, 25))])
    assert suggestions(result, spec, "stool") == [
        "the legs height is 2.5x the legs length; a stool's is 1-2x"
    ]
