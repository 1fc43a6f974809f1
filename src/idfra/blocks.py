"""Block sets: the blocks a design may use (the paper's file format, DESIGN §6).

A block set file is an object ``{key: {"dimensions": {"x","y","z"} | {"radius","height"},
"shape": "cuboid"|"cylinder", "number_available": int}}`` in millimetres. The
``dimensions`` field is the truth; a key whose size disagrees earns a warning.
"""

from __future__ import annotations

import math
import re
import warnings
from dataclasses import dataclass
from enum import StrEnum
from importlib import resources
from pathlib import Path
from typing import Any

from idfra.config import (
    MAX_BLOCK_DIMENSION_MM,
    MAX_BLOCKS_PER_TYPE,
    MIN_BLOCK_DIMENSION_MM,
    PHYSICS,
)
from idfra.errors import BlockSetError, shown
from idfra.jsonfile import read_json_file


class Shape(StrEnum):
    CUBOID = "cuboid"
    CYLINDER = "cylinder"


def format_mm(value: float) -> str:
    """A length as it appears in names: integers without a decimal point."""
    rounded = round(value)
    if abs(value - rounded) < 1e-6:
        return str(int(rounded))
    return f"{value:g}"


def size_label(extents_mm: tuple[float, float, float], shape: Shape | str) -> str:
    """``25x25x50-cuboid``; a cylinder is ``{2r}x{2r}x{h}-cylinder``."""
    x, y, z = extents_mm
    return f"{format_mm(x)}x{format_mm(y)}x{format_mm(z)}-{Shape(shape).value}"


def volume_m3(shape: Shape | str, extents_m: tuple[float, float, float]) -> float:
    """Volume of a cuboid or an upright cylinder from its x, y, z extents in metres."""
    x, y, z = extents_m
    if Shape(shape) is Shape.CYLINDER:
        return math.pi * (x / 2.0) ** 2 * z
    return x * y * z


@dataclass(frozen=True)
class BlockType:
    """One kind of block and how many of it exist.

    Args:
        key: the name in the block set file.
        shape: cuboid or cylinder.
        extents_mm: x, y, z extents in the block's own frame (a cylinder is (2r, 2r, h)).
        count: number available.
    """

    key: str
    shape: Shape
    extents_mm: tuple[float, float, float]
    count: int

    @property
    def label(self) -> str:
        return size_label(self.extents_mm, self.shape)

    @property
    def radius_mm(self) -> float:
        return self.extents_mm[0] / 2.0

    @property
    def height_mm(self) -> float:
        return self.extents_mm[2]

    @property
    def volume_m3(self) -> float:
        x, y, z = self.extents_mm
        return volume_m3(self.shape, (x / 1000.0, y / 1000.0, z / 1000.0))

    @property
    def mass_kg(self) -> float:
        return self.volume_m3 * PHYSICS.density_kg_m3

    def dimensions_json(self) -> dict[str, float]:
        """The ``dimensions`` field as the file format writes it."""
        if self.shape is Shape.CYLINDER:
            return {"radius": self.radius_mm, "height": self.height_mm}
        x, y, z = self.extents_mm
        return {"x": x, "y": y, "z": z}

    def describe(self) -> dict[str, Any]:
        """What a planner is shown: shape, dimensions and count (no key)."""
        return {
            "shape": self.shape.value,
            "dimensions": self.dimensions_json(),
            "number_available": self.count,
        }


@dataclass(frozen=True)
class BlockSet:
    name: str
    types: tuple[BlockType, ...]

    @property
    def total_blocks(self) -> int:
        return sum(t.count for t in self.types)

    def to_json(self) -> dict[str, Any]:
        return {t.key: t.describe() for t in self.types}


# The paper's 15 evaluated targets (Table I) with the block set each was built from.
PAPER_TARGETS: tuple[tuple[str, str], ...] = (
    ("bridge", "bridge"),
    ("burger", "burger"),
    ("ceiling fan", "ceilingfan"),
    ("couch", "couch"),
    ("dining table set", "dining"),
    ("Eiffel Tower", "eiffel_tower"),
    ("giraffe", "giraffe"),
    ("house", "house"),
    ("jungle", "jungle"),
    ("piano", "piano"),
    ("robot", "robot"),
    ("shark", "shark"),
    ("sheep", "sheep"),
    ("ship", "ship"),
    ("Taj Mahal", "tajmahal"),
)

_KEY_SIZE = re.compile(r"(\d+(?:\.\d+)?)x(\d+(?:\.\d+)?)x(\d+(?:\.\d+)?)")


def _positive_number(value: Any, where: str) -> float:
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise BlockSetError(f"{where}: expected a number, got {shown(value)}")
    number = float(value)
    if not math.isfinite(number) or not MIN_BLOCK_DIMENSION_MM <= number <= MAX_BLOCK_DIMENSION_MM:
        raise BlockSetError(
            f"{where}: must be at least {MIN_BLOCK_DIMENSION_MM:g} mm and at most "
            f"{MAX_BLOCK_DIMENSION_MM:g} mm, got {value!r}"
        )
    return number


def _parse_type(key: str, entry: Any, source: str) -> BlockType:
    where = f"{source}: block type {shown(key)}"
    if not isinstance(entry, dict):
        raise BlockSetError(f"{where}: expected an object, got {type(entry).__name__}")
    shape_raw = entry.get("shape")
    try:
        shape = Shape(str(shape_raw).lower())
    except ValueError:
        raise BlockSetError(
            f"{where}: field 'shape' must be 'cuboid' or 'cylinder', got {shown(shape_raw)}"
        ) from None
    dims = entry.get("dimensions")
    if not isinstance(dims, dict):
        raise BlockSetError(f"{where}: field 'dimensions' must be an object")
    fields = ("radius", "height") if shape is Shape.CYLINDER else ("x", "y", "z")
    for field in fields:
        if field not in dims:
            raise BlockSetError(f"{where}: field 'dimensions.{field}' is missing")
    values = [_positive_number(dims[f], f"{where}: field 'dimensions.{f}'") for f in fields]
    if shape is Shape.CYLINDER:
        extents = (2 * values[0], 2 * values[0], values[1])
    else:
        extents = (values[0], values[1], values[2])
    count_raw = entry.get("number_available")
    if isinstance(count_raw, float) and count_raw.is_integer():
        count_raw = int(count_raw)
    if (
        isinstance(count_raw, bool)
        or not isinstance(count_raw, int)
        or not 0 <= count_raw <= MAX_BLOCKS_PER_TYPE
    ):
        raise BlockSetError(
            f"{where}: field 'number_available' must be an integer from 0 to "
            f"{MAX_BLOCKS_PER_TYPE}, got {shown(count_raw)}"
        )
    block_type = BlockType(key=key, shape=shape, extents_mm=extents, count=count_raw)
    match = _KEY_SIZE.search(key)
    if match:
        key_size = tuple(float(g) for g in match.groups())
        if any(abs(a - b) > 1e-6 for a, b in zip(key_size, extents, strict=True)):
            warnings.warn(
                f"{where}: key says {'x'.join(match.groups())} but dimensions are "
                f"{block_type.label}; using the dimensions",
                stacklevel=3,
            )
    return block_type


def parse_blockset(data: Any, *, name: str, source: str) -> BlockSet:
    """Validate a decoded block set file."""
    if not isinstance(data, dict) or not data:
        raise BlockSetError(f"{source}: a block set must be a non-empty JSON object of block types")
    types = tuple(_parse_type(str(key), entry, source) for key, entry in data.items())
    return BlockSet(name=name, types=types)


def bundled_dir() -> Path:
    return Path(str(resources.files("idfra") / "blocksets"))


def bundled_names() -> list[str]:
    return sorted(p.stem for p in bundled_dir().glob("*.json"))


def load_blockset(name_or_path: str | Path) -> BlockSet:
    """A bundled set by name (``giraffe``) or a block set file by path."""
    text = str(name_or_path)
    path = Path(text)
    if not path.is_file():
        slug = text.strip().lower().replace(" ", "_").replace("-", "_")
        slug = slug.removesuffix("_blocks")
        candidate = bundled_dir() / f"{slug}.json"
        if not candidate.is_file():
            raise BlockSetError(
                f"{text}: no such block set file, nor a bundled set "
                f"(bundled: {', '.join(bundled_names())})"
            )
        path = candidate
    data = read_json_file(path, error=BlockSetError)
    return parse_blockset(data, name=path.stem, source=str(path))
