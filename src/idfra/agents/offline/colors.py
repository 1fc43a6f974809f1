"""The colours of a design: one per role, themes that make a target read as itself."""

from __future__ import annotations

from idfra.agents.offline.keywords import normalise

RGBA = tuple[float, float, float, float]


ROLE_COLORS: dict[str, RGBA] = {
    "leg": (0.45, 0.30, 0.18, 1.0),
    "body": (0.80, 0.60, 0.35, 1.0),
    "neck": (0.80, 0.60, 0.35, 1.0),
    "head": (0.70, 0.50, 0.30, 1.0),
    "tail": (0.55, 0.38, 0.22, 1.0),
    "detail": (0.90, 0.85, 0.70, 1.0),
    "base": (0.55, 0.55, 0.58, 1.0),
    "platform": (0.60, 0.58, 0.55, 1.0),
    "column": (0.75, 0.72, 0.68, 1.0),
    "spire": (0.85, 0.80, 0.70, 1.0),
    "top": (0.90, 0.30, 0.25, 1.0),
    "wall": (0.93, 0.87, 0.72, 1.0),
    "roof": (0.70, 0.22, 0.18, 1.0),
    "chimney": (0.55, 0.25, 0.20, 1.0),
    "door": (0.45, 0.28, 0.15, 1.0),
    "deck": (0.62, 0.45, 0.30, 1.0),
    "pier": (0.50, 0.50, 0.52, 1.0),
    "rail": (0.80, 0.35, 0.20, 1.0),
    "layer": (0.85, 0.65, 0.40, 1.0),
    "hull": (0.15, 0.25, 0.45, 1.0),
    "cabin": (0.95, 0.95, 0.95, 1.0),
    "mast": (0.55, 0.40, 0.25, 1.0),
    "funnel": (0.85, 0.20, 0.15, 1.0),
    "wheel": (0.12, 0.12, 0.12, 1.0),
    "chassis": (0.80, 0.15, 0.15, 1.0),
    "torso": (0.60, 0.62, 0.68, 1.0),
    "arm": (0.50, 0.52, 0.58, 1.0),
    "dome": (0.96, 0.96, 0.93, 1.0),
    "minaret": (0.93, 0.93, 0.90, 1.0),
    "seat": (0.35, 0.45, 0.70, 1.0),
    "backrest": (0.30, 0.40, 0.65, 1.0),
    "cushion": (0.85, 0.80, 0.60, 1.0),
    "hub": (0.30, 0.30, 0.32, 1.0),
    "blade": (0.62, 0.45, 0.28, 1.0),
    "ground": (0.40, 0.60, 0.30, 1.0),
    "trunk": (0.45, 0.30, 0.15, 1.0),
    "canopy": (0.20, 0.55, 0.20, 1.0),
    "fruit": (0.90, 0.40, 0.15, 1.0),
    "keys": (0.97, 0.97, 0.97, 1.0),
    "fin": (0.45, 0.50, 0.58, 1.0),
}
DEFAULT_COLOR: RGBA = (0.65, 0.65, 0.65, 1.0)

# target keyword -> role colours that make it read as that thing
THEMES: dict[str, dict[str, RGBA]] = {
    "giraffe": {r: (0.95, 0.72, 0.25, 1.0) for r in ("leg", "body", "neck", "head", "tail")}
    | {"detail": (0.55, 0.33, 0.12, 1.0)},
    "sheep": {
        "body": (0.96, 0.96, 0.93, 1.0),
        "detail": (0.99, 0.99, 0.97, 1.0),
        "leg": (0.15, 0.15, 0.15, 1.0),
        "head": (0.18, 0.18, 0.18, 1.0),
        "neck": (0.18, 0.18, 0.18, 1.0),
        "tail": (0.95, 0.95, 0.92, 1.0),
    },
    "dragon": {r: (0.20, 0.60, 0.25, 1.0) for r in ("leg", "body", "neck", "head", "tail")},
    "shark": {r: (0.50, 0.56, 0.64, 1.0) for r in ("body", "fin", "head", "tail", "detail")}
    | {"leg": (0.20, 0.35, 0.60, 1.0)},
    "robot": {"head": (0.75, 0.78, 0.82, 1.0), "leg": (0.40, 0.42, 0.48, 1.0)},
    "eiffel": {r: (0.45, 0.36, 0.28, 1.0) for r in ("leg", "platform", "column", "spire", "top")},
    "burger": {},
    "cake": {"layer": (0.98, 0.90, 0.85, 1.0), "detail": (0.95, 0.30, 0.40, 1.0)},
    "taj": {r: (0.96, 0.96, 0.93, 1.0) for r in ("base", "wall", "roof", "dome", "minaret")},
    "jungle": {"ground": (0.35, 0.55, 0.20, 1.0)},
    "piano": {
        "body": (0.08, 0.08, 0.08, 1.0),
        "leg": (0.10, 0.10, 0.10, 1.0),
        "detail": (0.10, 0.10, 0.10, 1.0),
        "seat": (0.25, 0.15, 0.10, 1.0),
    },
    "ceiling fan": {"blade": (0.55, 0.38, 0.22, 1.0), "hub": (0.85, 0.85, 0.80, 1.0)},
    "couch": {"seat": (0.55, 0.20, 0.20, 1.0), "backrest": (0.50, 0.18, 0.18, 1.0)},
}

# the layers of a burger, bottom to top
BURGER_LAYERS: list[tuple[str, RGBA]] = [
    ("bottom bun", (0.85, 0.62, 0.30, 1.0)),
    ("patty", (0.40, 0.22, 0.12, 1.0)),
    ("cheese", (0.98, 0.80, 0.15, 1.0)),
    ("lettuce", (0.35, 0.70, 0.25, 1.0)),
    ("tomato", (0.85, 0.15, 0.12, 1.0)),
    ("second patty", (0.38, 0.20, 0.10, 1.0)),
    ("onion", (0.92, 0.88, 0.92, 1.0)),
    ("pickles", (0.40, 0.55, 0.20, 1.0)),
    ("sauce", (0.80, 0.30, 0.10, 1.0)),
]
BUN_TOP: RGBA = (0.88, 0.65, 0.32, 1.0)


def theme_for(target: str) -> dict[str, RGBA]:
    text = normalise(target)  # as the keyword table reads it: "Ceiling-Fan" is a ceiling fan
    for keyword, theme in THEMES.items():
        if keyword in text:
            return theme
    return {}
