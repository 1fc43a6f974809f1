"""The keyword table: target names to archetypes, tolerant of case and punctuation."""

from __future__ import annotations

import pytest

from idfra.agents.offline.keywords import (
    FALLBACK,
    SYNONYMS,
    TRAITS,
    archetype_for,
    has_trait,
    match,
    normalise,
    parse_word_lists,
)
from idfra.agents.offline.tables import TableError


@pytest.mark.parametrize(
    ("target", "archetype"),
    [
        ("Taj Mahal", "domed"),
        ("taj-mahal!", "domed"),
        ("TajMahal", "domed"),
        ("Eiffel Tower", "tower"),
        ("dining table set", "table"),
        ("ceiling fan", "fan"),
        ("Ceiling-Fan", "fan"),
        ("giraffe", "quadruped"),
        ("sheep", "quadruped"),
        ("robot", "humanoid"),
        ("jungle", "garden"),
        ("ship", "boat"),
        ("shark", "fish"),
        ("couch", "seat"),
        ("burger", "stack"),
        ("piano", "piano"),
        ("house", "house"),
        ("Houses", "house"),
        ("bridge", "bridge"),
        ("lighthouse", "tower"),
        ("windmill", "fan"),
        ("dragon", "quadruped"),
    ],
)
def test_target_names_choose_their_archetype(target, archetype):
    assert archetype_for(target) == archetype


def test_longer_phrases_win_over_their_words():
    assert match("ceiling fan") == ("fan", "ceiling fan")


def test_unknown_names_get_the_fallback():
    assert match("") == (FALLBACK, None)
    assert archetype_for("a thing nobody listed") == FALLBACK


def test_traits_read_words_anywhere_in_the_name():
    assert has_trait("Baby Giraffe", "long_neck")
    assert has_trait("giraffes", "long_neck")
    assert not has_trait("cow", "long_neck")
    assert has_trait("birthday cake", "cake")
    assert not has_trait("pancake stack", "burger")


def test_an_unknown_trait_is_an_error_naming_the_known_ones():
    with pytest.raises(KeyError, match="long_neck"):
        has_trait("giraffe", "no such trait")


def test_the_table_file_gives_every_archetype_phrases_and_each_phrase_one_archetype():
    phrases = [p for words in SYNONYMS.values() for p in words]
    assert all(SYNONYMS.values())
    assert len(phrases) == len(set(phrases))
    assert all(p == normalise(p) for p in phrases)
    assert {"long_neck", "woolly", "seated_table", "burger", "cake"} <= set(TRAITS)


@pytest.mark.parametrize(
    "data",
    [
        {},
        {"synonyms": ["giraffe"]},
        {"synonyms": {"quadruped": "giraffe"}},
        {"synonyms": {"quadruped": ["giraffe", ""]}},
        {"synonyms": {"quadruped": ["giraffe", 3]}},
    ],
)
def test_a_malformed_word_table_is_refused_with_where(data):
    with pytest.raises(TableError, match=r"synonyms"):
        parse_word_lists(data, "synonyms")


def test_a_well_formed_word_table_keeps_its_order():
    data = {"synonyms": {"b": ["x y", "z"], "a": ["w"]}}
    assert list(parse_word_lists(data, "synonyms").items()) == [("b", ("x y", "z")), ("a", ("w",))]
