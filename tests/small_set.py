"""A block set of three blocks (two 25 mm cubes and one 90×70×20 slab): the smallest set the
offline designer builds a target from, for tests of the loop, the experiment and the stores
where the physics of a large build is not what is under test (a build of it takes about a
fifth of a giraffe's robot time)."""

from __future__ import annotations

import json
from pathlib import Path

SMALL_SET = {
    "small-25x25x25-cuboid": {
        "dimensions": {"x": 25, "y": 25, "z": 25}, "shape": "cuboid", "number_available": 2,
    },
    "large-90x70x20-cuboid": {
        "dimensions": {"x": 90, "y": 70, "z": 20}, "shape": "cuboid", "number_available": 1,
    },
}  # fmt: skip


def small_set_file(folder: Path) -> Path:
    """`SMALL_SET` written as ``folder/small.json`` (a block-set file, as a user passes one)."""
    path = folder / "small.json"
    path.write_text(json.dumps(SMALL_SET))
    return path
