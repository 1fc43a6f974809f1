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
