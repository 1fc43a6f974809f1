"""The shape score's exact values on hand-placed boxes of a small stool spec.

Every number below follows from the boxes by hand: the rest tolerance and overlap at their
edges, each measure, the proportion fall-off, the weights of optional parts, the advice words.
"""

from __future__ import annotations

import math

import pytest

from idfra.blocks import BlockType, Shape
from idfra.shape import (
    BuiltBlock,
    assign,
    block_noun,
    fits,
    parse_spec,
    score_shape,
    suggestions,
)
from idfra.shape.score import measure, on_table, rests_on

STOOL = {
    "parts": [
        {"name": "legs", "words": ["leg"], "count": [2, 4]},
        {"name": "seat", "words": ["seat"], "on": "legs"},
        {"name": "back", "words": ["back"], "on": "seat", "optional": True, "add": "top",
         "fit": "post"},
        {"name": "cushion", "words": ["cushion"], "on": "seat", "optional": True},
    ],
    "proportions": [
        {"name": "seat per legs", "of": "seat.length", "per": "legs.height", "range": [1, 2]},
    ],
}  # fmt: skip
SPEC = parse_spec("stool", STOOL)


def box(name: str, centre: tuple[float, float, float], extents: tuple[float, float, float],
        *, in_place: bool = True, index: int = 0) -> BuiltBlock:  # fmt: skip
    return BuiltBlock(index, name, centre, extents, in_place)


def legs(height: float = 30.0, count: int = 2) -> list[BuiltBlock]:
    xs = [-20.0, 20.0, -10.0, 10.0][:count]
    return [box(f"leg {k + 1}", (x, 0.0, height / 2), (10, 10, height)) for k, x in enumerate(xs)]


def seat(z_bottom: float = 30.0, length: float = 60.0) -> BuiltBlock:
    return box("seat", (0.0, 0.0, z_bottom + 5), (length, 20, 10))


def parts_of(result) -> dict:
    return {p.name: p for p in result.parts}


# --- resting, on the table, measures --------------------------------------------------------

LOWER = box("lower", (0, 0, 10), (40, 40, 20))  # top at 20, x and y from -20 to 20


@pytest.mark.parametrize(
    ("centre", "rests"),
    [
        ((0, 0, 31.0), True),  # bottom 6 mm above the top: within the tolerance
        ((0, 0, 31.5), False),  # 6.5 mm: beyond it
        ((0, 0, 19.0), True),  # bottom 6 mm into the lower box
        ((0, 0, 18.5), False),
        ((23.0, 0, 25), True),  # 2 mm of overlap along x
        ((23.5, 0, 25), False),  # 1.5 mm along x
        ((0, -23.0, 25), True),  # 2 mm along y
        ((0, -23.5, 25), False),
    ],
)
def test_a_box_rests_within_6_mm_vertically_with_2_mm_of_overlap_on_both_axes(centre, rests):
    assert rests_on(box("upper", centre, (10, 10, 10)), LOWER) is rests


def test_a_box_is_on_the_table_when_its_bottom_is_within_6_mm_of_it():
    assert on_table(box("b", (0, 0, 11.0), (10, 10, 10)))  # bottom at 6
    assert not on_table(box("b", (0, 0, 11.5), (10, 10, 10)))


def test_each_measure_of_two_boxes():
    blocks = [box("a", (0, 0, 10), (40, 20, 20)), box("b", (30, 5, 35), (10, 10, 10))]
    assert [measure(blocks, what) for what in ("count", "top", "height", "length", "width")] == [
        2.0, 40.0, 40.0, 55.0, 20.0,
    ]  # fmt: skip
    assert measure([], "height") is None


# --- the score -------------------------------------------------------------------------------


def test_a_good_stool_without_its_optional_parts_scores_3_of_3_3():
    result = score_shape(SPEC, [*legs(), seat()])
    # legs 1 + seat 1 + proportion 1, over weights 1 + 1 + 0.3 (back: absent, addable)
    # + 0 (cushion: absent, not addable) + 1
    assert result.score == round(3 / 3.3, 3) == 0.909
    got = parts_of(result)
    assert (got["legs"].expected, got["legs"].found, got["legs"].in_place) == (2, 2, 2)
    assert got["seat"].rests_on == "legs" and got["seat"].rests_ok is True
    assert got["back"].score == 0.0 and got["back"].rests_ok is None and got["back"].optional
    (proportion,) = result.proportions
    assert (proportion.value, proportion.score) == (2.0, 1.0)
    assert (proportion.of, proportion.per, proportion.range) == ("seat.length", "legs.height",
                                                                 (1.0, 2.0))  # fmt: skip
    assert result.unmatched == ()


def test_a_back_in_place_brings_the_stool_to_1():
    back = box("back", (0, 0, 55), (10, 20, 30))
    assert score_shape(SPEC, [*legs(), seat(), back]).score == 1.0


def test_a_fallen_cushion_counts_with_its_optional_weight_and_scores_0():
    cushion = box("cushion", (80, 0, 5), (20, 20, 10), in_place=False)
    back = box("back", (0, 0, 55), (10, 20, 30))
    result = score_shape(SPEC, [*legs(), seat(), back, cushion])
    assert result.score == round(3.3 / 3.6, 3) == 0.917
    got = parts_of(result)["cushion"]
    assert (got.found, got.in_place, got.score, got.rests_ok) == (1, 0, 0.0, None)


def test_one_leg_of_the_two_expected_scores_half():
    result = score_shape(SPEC, [*legs(count=1), seat()])
    assert parts_of(result)["legs"].score == 0.5
    assert result.score == round(2.5 / 3.3, 3) == 0.758


def test_more_legs_than_expected_score_no_more_than_1():
    assert parts_of(score_shape(SPEC, [*legs(count=4), seat()]))["legs"].score == 1.0


def test_a_seat_on_the_table_beside_the_legs_keeps_half_its_score():
    fallen = box("seat", (100, 0, 5), (60, 20, 10))
    result = score_shape(SPEC, [*legs(), fallen])
    got = parts_of(result)["seat"]
    assert (got.score, got.rests_ok) == (0.5, False)
    assert result.score == round(2.5 / 3.3, 3)


def test_only_the_lowest_blocks_of_a_part_must_rest_on_what_the_spec_says():
    # two seat slabs: the upper rests on the lower, the lower on the legs
    upper = box("seat top", (0, 0, 45), (60, 20, 10))
    result = score_shape(SPEC, [*legs(), seat(), upper])
    assert parts_of(result)["seat"].rests_ok is True
    raised = box("seat", (0, 0, 55), (60, 20, 10))  # 20 mm above the legs
    assert parts_of(score_shape(SPEC, [*legs(), raised, upper]))["seat"].rests_ok is False


def test_any_of_the_alternatives_it_may_rest_on_will_do():
    spec = parse_spec(
        "x", {"parts": [{"name": "post", "words": ["post"], "on": "table|base"},
                        {"name": "base", "words": ["base"]}]},
    )  # fmt: skip
    on_base = [box("base", (0, 0, 5), (40, 40, 10)), box("post", (0, 0, 20), (10, 10, 20))]
    on_floor = [box("base", (0, 0, 5), (40, 40, 10)), box("post", (80, 0, 10), (10, 10, 20))]
    floating = [box("base", (0, 0, 5), (40, 40, 10)), box("post", (80, 0, 40), (10, 10, 20))]
    assert [parts_of(score_shape(spec, b))["post"].rests_ok for b in (on_base, on_floor)] == [
        True, True,
    ]  # fmt: skip
    got = parts_of(score_shape(spec, floating))["post"]
    assert (got.rests_ok, got.rests_on) == (False, "table|base")


@pytest.mark.parametrize(
    ("leg_height", "value", "score"),
    [
        (30.0, 2.0, 1.0),  # the high end of the range
        (60.0, 1.0, 1.0),  # the low end
        (20.0, 3.0, round(1 - math.log(3 / 2) / math.log(2), 3)),  # 1.5x over: 0.415
        (80.0, 0.75, round(1 - math.log(1 / 0.75) / math.log(2), 3)),  # under: 0.585
        (15.0, 4.0, 0.0),  # twice the high end scores 0
        (10.0, 6.0, 0.0),  # and further stays at 0
    ],
)
def test_a_proportion_scores_1_in_range_and_falls_to_0_at_twice_outside(leg_height, value, score):
    (proportion,) = score_shape(SPEC, [*legs(leg_height), seat(z_bottom=leg_height)]).proportions
    assert (proportion.value, proportion.score) == (value, score)


def test_a_proportion_of_an_absent_part_has_no_value_and_scores_0():
    result = score_shape(SPEC, [seat(z_bottom=0)])
    (proportion,) = result.proportions
    assert (proportion.value, proportion.score) == (None, 0.0)
    # legs 0, seat on no legs: half, the proportion 0; weights 1 + 1 + 0.3 + 1
    assert result.score == round(0.5 / 3.3, 3) == 0.152


def test_a_fallen_part_is_measured_without_its_fallen_blocks():
    fallen_leg = box("leg 3", (0, 60, 5), (10, 30, 10), in_place=False)
    result = score_shape(SPEC, [*legs(), seat(), fallen_leg])
    assert result.proportions[0].value == 2.0
    got = parts_of(result)["legs"]
    assert (got.found, got.in_place) == (3, 2)


def test_the_whole_build_is_measured_from_its_blocks_in_place():
    spec = parse_spec(
        "x",
        {
            "parts": [{"name": "legs", "words": ["leg"], "count": [2, 4]},
                      {"name": "seat", "words": ["seat"], "on": "legs"}],
            "proportions": [{"of": "all.height", "per": "seat.length", "range": [0.1, 0.2]}],
        },
    )  # fmt: skip
    lamp = box("lamp", (0, 0, 100), (5, 5, 10), in_place=False)  # not counted: not in place
    result = score_shape(spec, [*legs(), seat(), lamp])
    (proportion,) = result.proportions
    assert proportion.name == "proportion 1" and proportion.of == "all.height"
    assert proportion.value == round(40 / 60, 3)
    assert result.unmatched == ("lamp",)


def test_the_breakdown_names_every_part_and_proportion():
    result = score_shape(SPEC, [*legs(), seat()])
    breakdown = result.breakdown()
    assert breakdown["archetype"] == "stool"
    assert breakdown["parts"]["legs"] == {
        "score": 1.0, "expected": 2, "found": 2, "in_place": 2, "rests_on": "table",
        "rests_ok": True, "optional": False,
    }  # fmt: skip
    assert list(breakdown["parts"]) == ["legs", "seat", "back", "cushion"]
    assert breakdown["proportions"] == {
        "seat per legs": {"of": "seat.length", "per": "legs.height", "value": 2.0,
                          "range": [1.0, 2.0], "score": 1.0},
    }  # fmt: skip
    assert breakdown["unmatched_blocks"] == []


def test_each_block_goes_to_the_first_part_its_name_names():
    blocks = [box("leg under the seat", (0, 0, 5), (5, 5, 5)), box("seat", (0, 0, 5), (5, 5, 5)),
              box("lamp", (0, 0, 5), (5, 5, 5))]  # fmt: skip
    assigned = assign(SPEC, blocks)
    assert {name: [b.name for b in own] for name, own in assigned.items()} == {
        "legs": ["leg under the seat"], "seat": ["seat"], "back": [], "cushion": [],
    }  # fmt: skip


# --- what a block can make, and its words ----------------------------------------------------


def block_type(extents: tuple[float, float, float], shape: Shape = Shape.CUBOID) -> BlockType:
    return BlockType(key="t", shape=shape, extents_mm=extents, count=1)


@pytest.mark.parametrize(
    ("extents", "fit", "ok"),
    [
        ((30, 30, 30), "small", True),
        ((31, 31, 31), "small", False),  # too large
        ((15, 15, 30), "small", True),  # exactly twice as long as thick
        ((14, 15, 30), "small", False),  # more than twice
        ((20, 10, 30), "post", True),  # 1.5 times its widest side
        ((20, 10, 29), "post", False),
        ((50, 40, 24), "slab", True),  # 0.6 of its narrowest side
        ((50, 40, 25), "slab", False),
        ((50, 40, 25), "any", True),
    ],
)
def test_what_a_block_type_can_make(extents, fit, ok):
    assert fits(block_type(extents), fit) is ok


def test_block_nouns_name_cubes_cylinders_and_other_blocks_singular_and_plural():
    assert block_noun(block_type((25, 25, 25)), 1) == "25 mm cube"
    assert block_noun(block_type((25, 25, 25)), 2) == "25 mm cubes"
    assert block_noun(block_type((30, 30, 50), Shape.CYLINDER), 3) == "30 mm x 50 mm cylinders"
    assert block_noun(block_type((30, 30, 50), Shape.CYLINDER), 1) == "30 mm x 50 mm cylinder"
    assert block_noun(block_type((90, 70, 20)), 1) == "90x70x20 block"
    assert block_noun(block_type((25, 25, 50)), 0) == "25x25x50 blocks"


# --- advice ----------------------------------------------------------------------------------


def test_advice_for_absent_fallen_short_and_misplaced_parts_in_that_order():
    spec = parse_spec(
        "stool",
        {
            "parts": [{"name": "legs", "words": ["leg"], "count": [3, 4]},
                      {"name": "seat", "words": ["seat"], "on": "legs|rail"},
                      {"name": "rail", "words": ["rail"]},
                      {"name": "back", "words": ["back"], "count": [2, 2], "on": "seat"}],
        },
    )  # fmt: skip
    blocks = [
        *legs(),  # 2 of the 3 a good design has
        box("seat", (100, 0, 5), (60, 20, 10)),  # on the table, not on the legs
        box("back", (0, 0, 55), (10, 20, 30)),
        box("back", (0, 60, 5), (10, 20, 30), in_place=False),
    ]
    assert suggestions(score_shape(spec, blocks), spec, "stool") == [
        "extend the legs: 2 block(s), a good design has 3 or more",
        "rest the seat on the legs or the rail: as built it does not",
        "add the rail: no block of the plan is named for it",
        "steady the back: 1 of its 2 blocks toppled or dropped in the build",
        "rest the back on the seat: as built it does not",
    ]


def test_advice_names_a_proportion_out_of_range_and_not_one_in_range():
    short_legs = score_shape(SPEC, [*legs(20.0), seat(z_bottom=20.0)])
    assert suggestions(short_legs, SPEC, "stool") == [
        "the seat length is 3.0x the legs height; a stool's is 1-2x",
    ]
    assert suggestions(score_shape(SPEC, [*legs(), seat()]), SPEC, "stool") == []


def test_advice_on_the_whole_build_says_so():
    spec = parse_spec(
        "x",
        {"parts": [{"name": "seat", "words": ["seat"]}],
         "proportions": [{"of": "all.height", "per": "seat.length", "range": [0.5, 2.5]}]},
    )  # fmt: skip
    result = score_shape(spec, [seat(z_bottom=0)])
    assert suggestions(result, spec, "chair") == [
        "the whole build's height is 0.2x the seat length; a chair's is 0.5-2.5x",
    ]


def test_free_blocks_that_fit_are_offered_for_an_absent_optional_part_most_plentiful_first():
    result = score_shape(SPEC, [*legs(), seat()])
    post, tall_post, cube = (block_type((20, 20, 40)), block_type((10, 10, 60)),
                             block_type((25, 25, 25)))  # fmt: skip
    # the back wants a post; the cushion cannot be added, so it gets no advice
    offered = suggestions(result, SPEC, "stool", free=[(post, 1), (tall_post, 3), (cube, 5)])
    assert offered == ["3 unused 10x10x60 blocks could make the back"]
    assert suggestions(result, SPEC, "stool", free=[(post, 0), (cube, 5)]) == []
    with_back = score_shape(SPEC, [*legs(), seat(), box("back", (0, 0, 55), (10, 20, 30))])
    assert suggestions(with_back, SPEC, "stool", free=[(post, 2)]) == []


@pytest.mark.parametrize("order", [(0, 1, 2), (1, 0, 2), (2, 1, 0)])
@pytest.mark.parametrize(
    ("sides", "fit", "ok"),
    [
        ((31, 20, 20), "small", False),  # one side too long, whichever it is
        ((30, 14, 20), "small", False),  # one side more than twice the thinnest
        ((20, 9, 20), "small", False),
        ((30, 20, 20), "small", True),
    ],
)
def test_a_small_block_is_small_whichever_way_it_is_turned(order, sides, fit, ok):
    extents = tuple(float(sides[i]) for i in order)
    assert fits(block_type(extents), fit) is ok


@pytest.mark.parametrize("extents", [(30, 25, 25), (25, 30, 25), (25, 25, 30), (25, 20, 25)])
def test_a_cuboid_with_one_different_side_is_not_a_cube(extents):
    x, y, z = extents
    assert block_noun(block_type(extents), 1) == f"{x}x{y}x{z} block"
