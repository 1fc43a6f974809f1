"""What a good design of a kind of thing has: parts, relations, proportion ranges.

A ``ShapeSpec`` is data (see the archetypes' shape file); this module only gives it
types and validates it, naming the archetype and the field that is wrong.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from typing import Any

from idfra.errors import InputError

TABLE = "table"
ALL = "all"
MEASURES = ("height", "length", "width", "top", "count")
PLACEMENTS = ("top", "sides", "front", "back", "corner", "beside")
FITS = ("small", "post", "slab", "any")


def normalise_name(text: str) -> str:
    """Lower case, words separated by single spaces (``"Upper-Neck_2"`` -> ``"upper neck 2"``)."""
    return " ".join(re.sub(r"[^a-z0-9]+", " ", text.lower()).split())


@dataclass(frozen=True)
class PartSpec:
    name: str
    words: tuple[str, ...]
    count: tuple[int, int]
    on: tuple[str, ...]  # "table" or part names; any of them will do
    optional: bool = False
    add: str | None = None
    fit: str = "any"

    def names_block(self, block_name: str) -> bool:
        """Does a plan block's name mark it as this part (whole words, plural too)?"""
        text = f" {normalise_name(block_name)} "
        for word in self.words:
            w = normalise_name(word)
            if any(f" {form} " in text for form in (w, w + "s", w + "es")):
                return True
        return False


@dataclass(frozen=True)
class ProportionSpec:
    name: str
    of: tuple[str, str]  # (part or "all", measure)
    per: tuple[str, str]
    range: tuple[float, float]


@dataclass(frozen=True)
class ShapeSpec:
    archetype: str
    parts: tuple[PartSpec, ...]
    proportions: tuple[ProportionSpec, ...]

    def part(self, name: str) -> PartSpec | None:
        return next((p for p in self.parts if p.name == name), None)

    def part_of(self, block_name: str) -> PartSpec | None:
        """The first part whose words the block's name contains."""
        return next((p for p in self.parts if p.names_block(block_name)), None)


def _fail(where: str, message: str) -> InputError:
    return InputError(f"shape spec {where}: {message}")


def _measure(text: Any, where: str, parts: set[str]) -> tuple[str, str]:
    if not isinstance(text, str) or "." not in text:
        raise _fail(where, f"expected '<part>.<measure>', got {text!r}")
    part, measure = text.split(".", 1)
    if part != ALL and part not in parts:
        raise _fail(where, f"unknown part {part!r}")
    if measure not in MEASURES:
        raise _fail(where, f"unknown measure {measure!r} (one of {', '.join(MEASURES)})")
    return part, measure


def _proportions(raw: Any, where: str, parts: set[str]) -> tuple[ProportionSpec, ...]:
    if not isinstance(raw, list):
        raise _fail(where, "proportions must be a list")
    out = []
    for k, item in enumerate(raw):
        at = f"{where}.proportions[{k}]"
        low, high = item.get("range", (None, None))
        if not (isinstance(low, int | float) and isinstance(high, int | float) and 0 < low <= high):
            raise _fail(at, "range must be [low, high] with 0 < low <= high")
        out.append(
            ProportionSpec(
                name=str(item.get("name") or f"proportion {k + 1}"),
                of=_measure(item.get("of"), at, parts),
                per=_measure(item.get("per"), at, parts),
                range=(float(low), float(high)),
            )
        )
    return tuple(out)


def parse_spec(archetype: str, raw: dict[str, Any], target_words: str = "") -> ShapeSpec:
    """A spec from its data; ``targets.<word>`` proportions apply when ``target_words``
    (a normalised target name) contains the word."""
    where = archetype
    parts: list[PartSpec] = []
    for k, item in enumerate(raw.get("parts") or []):
        at = f"{where}.parts[{k}]"
        if not isinstance(item, dict) or not item.get("name") or not item.get("words"):
            raise _fail(at, "a part needs a name and words")
        count = item.get("count", [1, 1])
        if not (isinstance(count, list) and len(count) == 2 and 1 <= count[0] <= count[1]):
            raise _fail(at, f"count must be [fewest, most] with 1 <= fewest <= most, got {count!r}")
        add = item.get("add")
        if add is not None and add not in PLACEMENTS:
            raise _fail(at, f"add must be one of {', '.join(PLACEMENTS)}, got {add!r}")
        fit = item.get("fit", "any")
        if fit not in FITS:
            raise _fail(at, f"fit must be one of {', '.join(FITS)}, got {fit!r}")
        parts.append(
            PartSpec(
                name=str(item["name"]),
                words=tuple(str(w) for w in item["words"]),
                count=(int(count[0]), int(count[1])),
                on=tuple(str(item.get("on", TABLE)).split("|")),
                optional=bool(item.get("optional", False)),
                add=add,
                fit=fit,
            )
        )
    if not parts:
        raise _fail(where, "no parts")
    names = {p.name for p in parts}
    for part in parts:
        unknown = [o for o in part.on if o != TABLE and o not in names]
        if unknown:
            raise _fail(f"{where}.{part.name}", f"'on' names unknown part {unknown[0]!r}")
    proportions = _proportions(raw.get("proportions", []), where, names)
    for word, override in (raw.get("targets") or {}).items():
        if f" {normalise_name(word)} " in f" {target_words} " and "proportions" in override:
            proportions = _proportions(override["proportions"], f"{where}.targets.{word}", names)
    return ShapeSpec(archetype, tuple(parts), proportions)
