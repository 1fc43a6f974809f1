"""Shape specs: data validated with the archetype and field named."""

from __future__ import annotations

import pytest

from idfra.errors import InputError
from idfra.shape import parse_spec
from idfra.shape.spec import PartSpec


def test_part_words_match_whole_words_and_plurals() -> None:
    legs = PartSpec("legs", ("leg",), (1, 4), ("table",))
    assert legs.names_block("Front-Left_Leg") and legs.names_block("two legs")
    assert not legs.names_block("legacy block")


def test_a_spec_naming_an_unknown_part_is_refused_with_its_place() -> None:
    raw = {"parts": [{"name": "legs", "words": ["leg"], "on": "floor"}]}
    with pytest.raises(InputError, match=r"shape spec x\.legs: 'on' names unknown part 'floor'"):
        parse_spec("x", raw)


def test_names_are_lower_case_words_and_plurals_in_es_match():
    from idfra.shape import normalise_name

    assert normalise_name("Upper-Neck_2  (left)") == "upper neck 2 left"
    bench = PartSpec("benches", ("bench",), (1, 1), ("table",))
    assert bench.names_block("two benches") and bench.names_block("Bench")
    assert not bench.names_block("benchmark")


RAW = {
    "parts": [
        {"name": "legs", "words": ["leg"], "count": [2, 4]},
        {"name": "top", "words": ["top", "slab"], "on": "legs|table", "optional": True,
         "add": "top", "fit": "slab"},
    ],
    "proportions": [{"name": "flat", "of": "top.length", "per": "legs.height", "range": [1, 3]}],
    "targets": {"coffee table": {"proportions": [
        {"of": "top.length", "per": "legs.height", "range": [2, 5]}]}},
}  # fmt: skip


def test_a_spec_is_parsed_with_its_defaults_and_a_target_override():
    spec = parse_spec("table", RAW)
    legs, top = spec.parts
    assert (legs.count, legs.on, legs.optional, legs.add, legs.fit) == (
        (2, 4), ("table",), False, None, "any",
    )  # fmt: skip
    assert (top.words, top.on, top.optional, top.add, top.fit) == (
        ("top", "slab"), ("legs", "table"), True, "top", "slab",
    )  # fmt: skip
    (flat,) = spec.proportions
    assert (flat.name, flat.of, flat.per, flat.range) == (
        "flat", ("top", "length"), ("legs", "height"), (1.0, 3.0),
    )  # fmt: skip
    assert spec.part("top") is top and spec.part("seat") is None
    assert spec.part_of("the slab") is top and spec.part_of("lamp") is None
    coffee = parse_spec("table", RAW, target_words="low coffee table")
    assert [(q.name, q.range) for q in coffee.proportions] == [("proportion 1", (2.0, 5.0))]
    assert parse_spec("table", RAW, target_words="coffee").proportions == spec.proportions
    a_part_only = {"parts": [{"name": "legs", "words": ["leg"]}]}
    bare = parse_spec("x", a_part_only)
    assert bare.parts[0].count == (1, 1) and bare.proportions == ()


@pytest.mark.parametrize(
    ("change", "message"),
    [
        ({"parts": []}, r"shape spec t: no parts"),
        ({"parts": [{"name": "legs"}]}, r"shape spec t\.parts\[0\]: a part needs a name and words"),
        ({"parts": [{"words": ["leg"]}]}, r"t\.parts\[0\]: a part needs a name and words"),
        ({"parts": ["legs"]}, r"t\.parts\[0\]: a part needs a name and words"),
        (
            {"parts": [{"name": "l", "words": ["leg"], "count": [0, 2]}]},
            r"t\.parts\[0\]: count must be \[fewest, most\] with 1 <= fewest <= most, got \[0, 2\]",
        ),
        ({"parts": [{"name": "l", "words": ["leg"], "count": [3, 2]}]}, r"got \[3, 2\]"),
        ({"parts": [{"name": "l", "words": ["leg"], "count": [1]}]}, r"got \[1\]"),
        (
            {"parts": [{"name": "l", "words": ["leg"], "add": "under"}]},
            r"add must be one of top, sides, front, back, corner, beside, got 'under'",
        ),
        (
            {"parts": [{"name": "l", "words": ["leg"], "fit": "huge"}]},
            r"t\.parts\[0\]: fit must be one of small, post, slab, any, got 'huge'",
        ),
        ({"proportions": {"of": "legs.height"}}, r"shape spec t: proportions must be a list"),
        (
            {"proportions": [{"of": "legs.height", "per": "top.length", "range": [0, 1]}]},
            r"t\.proportions\[0\]: range must be \[low, high\] with 0 < low <= high",
        ),
        (
            {"proportions": [{"of": "legs.height", "per": "top.length", "range": [2, 1]}]},
            r"range must be",
        ),
        ({"proportions": [{"of": "legs.height", "per": "top.length"}]}, r"range must be"),
        (
            {"proportions": [{"of": "legsheight", "per": "top.length", "range": [1, 2]}]},
            r"t\.proportions\[0\]: expected '<part>\.<measure>', got 'legsheight'",
        ),
        ({"proportions": [{"of": 3, "per": "top.length", "range": [1, 2]}]}, r"got 3"),
        (
            {"proportions": [{"of": "seat.height", "per": "top.length", "range": [1, 2]}]},
            r"t\.proportions\[0\]: unknown part 'seat'",
        ),
        (
            {"proportions": [{"of": "legs.girth", "per": "top.length", "range": [1, 2]}]},
            r"unknown measure 'girth' \(one of height, length, width, top, count\)",
        ),
        (
            {"proportions": [{"of": "all.height", "per": "top.depth", "range": [1, 2]}]},
            r"unknown measure 'depth'",
        ),
        (
            {
                "targets": {
                    "coffee": {
                        "proportions": [{"of": "x.height", "per": "legs.height", "range": [1, 2]}]
                    }
                }
            },
            r"t\.targets\.coffee\.proportions\[0\]: unknown part 'x'",
        ),
    ],
)
def test_each_bad_field_is_refused_naming_its_place(change, message):
    raw = {**RAW, **change}
    with pytest.raises(InputError, match=message):
        parse_spec("t", raw, target_words="coffee")
