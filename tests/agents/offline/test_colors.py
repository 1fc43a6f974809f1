"""Role colours and themes from the colour table."""

from __future__ import annotations

import pytest

from idfra.agents.offline.colors import (
    BURGER_LAYERS,
    DEFAULT_COLOR,
    ROLE_COLORS,
    THEMES,
    parse_rgba,
    theme_for,
)
from idfra.agents.offline.tables import TableError


def test_themes_follow_the_normalised_target_name():
    assert theme_for("Ceiling-Fan") == THEMES["ceiling fan"]
    assert theme_for("a tall giraffe") == THEMES["giraffe"]
    assert theme_for("teapot") == {}


def test_every_themed_role_has_a_plain_colour_too():
    for keyword, theme in THEMES.items():
        assert set(theme) <= set(ROLE_COLORS), keyword


def test_the_table_gives_rgba_colours_and_named_burger_layers():
    assert len(DEFAULT_COLOR) == 4
    assert BURGER_LAYERS[0][0] == "bottom bun"
    assert len({name for name, _ in BURGER_LAYERS}) == len(BURGER_LAYERS)


@pytest.mark.parametrize("value", [[0.1, 0.2, 0.3], [0.1, 0.2, 0.3, 1.5], [0, 0, True, 1], "red"])
def test_a_colour_that_is_not_rgba_in_0_to_1_is_refused_with_where(value):
    with pytest.raises(TableError, match=r"roles\.leg"):
        parse_rgba(value, "roles.leg")


def test_a_colour_keeps_its_numbers_as_floats():
    assert parse_rgba([1, 0.5, 0, 1], "x") == (1.0, 0.5, 0.0, 1.0)
