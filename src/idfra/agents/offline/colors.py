"""The colours of a design: one per role, themes that make a target read as itself.

The colours live in the package data file ``colors.toml``: a colour per role, a theme per
target keyword (role colours that make the design read as that thing), and the layers of
a burger.
"""

from __future__ import annotations

from typing import Any

from idfra.agents.offline.keywords import normalise
from idfra.agents.offline.tables import TableError, load_table

RGBA = tuple[float, float, float, float]

COLORS_FILE = "colors.toml"


def parse_rgba(value: Any, where: str) -> RGBA:
    """A colour from the table, ``[r, g, b, a]`` in 0..1; ``where`` names it in errors."""
    if (
        not isinstance(value, list)
        or len(value) != 4
        or not all(isinstance(v, int | float) and not isinstance(v, bool) for v in value)
        or not all(0.0 <= v <= 1.0 for v in value)
    ):
        raise TableError(f"{COLORS_FILE}: {where} must be [r, g, b, a] in 0..1, got {value!r}")
    r, g, b, a = (float(v) for v in value)
    return (r, g, b, a)


def _table(data: dict[str, Any], key: str, where: str) -> dict[str, Any]:
    table = data.get(key)
    if not isinstance(table, dict):
        raise TableError(f"{COLORS_FILE}: expected a table {where}")
    return table


def _role_colors(table: dict[str, Any], where: str) -> dict[str, RGBA]:
    return {role: parse_rgba(value, f"{where}.{role}") for role, value in table.items()}


def _themes(data: dict[str, Any]) -> dict[str, dict[str, RGBA]]:
    themes = _table(data, "themes", "[themes]")
    return {
        keyword: _role_colors(_table(themes, keyword, f"[themes.{keyword}]"), f"themes.{keyword}")
        for keyword in themes
    }


def _burger_layers(data: dict[str, Any]) -> list[tuple[str, RGBA]]:
    layers = data.get("burger_layers")
    if not isinstance(layers, list) or not layers:
        raise TableError(f"{COLORS_FILE}: expected [[burger_layers]] entries")
    found: list[tuple[str, RGBA]] = []
    for k, layer in enumerate(layers):
        name = layer.get("name") if isinstance(layer, dict) else None
        if not isinstance(name, str) or not name:
            raise TableError(f"{COLORS_FILE}: burger layer {k + 1} needs a name")
        found.append((name, parse_rgba(layer.get("color"), f"burger layer {name!r} color")))
    return found


_DATA = load_table(COLORS_FILE)
# role -> colour
ROLE_COLORS: dict[str, RGBA] = _role_colors(_table(_DATA, "roles", "[roles]"), "roles")
DEFAULT_COLOR: RGBA = parse_rgba(_DATA.get("default"), "default")
# target keyword -> role colours that make it read as that thing
THEMES: dict[str, dict[str, RGBA]] = _themes(_DATA)
# the layers of a burger, bottom to top
BURGER_LAYERS: list[tuple[str, RGBA]] = _burger_layers(_DATA)
BUN_TOP: RGBA = parse_rgba(_DATA.get("bun_top"), "bun_top")


def theme_for(target: str) -> dict[str, RGBA]:
    text = normalise(target)  # as the keyword table reads it: "Ceiling-Fan" is a ceiling fan
    for keyword, theme in THEMES.items():
        if keyword in text:
            return theme
    return {}
