"""The keyword table: target names to archetypes, tolerant of case and punctuation."""

from __future__ import annotations

import pytest

from idfra.agents.offline.keywords import FALLBACK, archetype_for, match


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
