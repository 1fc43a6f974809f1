"""What the experiment benchmarks (bench_cluster.py, bench_throughput.py) share: the three-block
set their specs build with (two cubes and a slab: quick robot builds), and the environment of
the driver process they start (no model variables and no Ray address of the caller's)."""

from __future__ import annotations

import json
import os
from pathlib import Path

SMALL_SET = {
    "small-25x25x25-cuboid": {
        "dimensions": {"x": 25, "y": 25, "z": 25}, "shape": "cuboid", "number_available": 2,
    },
    "large-90x70x20-cuboid": {
        "dimensions": {"x": 90, "y": 70, "z": 20}, "shape": "cuboid", "number_available": 1,
    },
}  # fmt: skip
SMALL_SET_FILE = "small.json"


def write_small_set(folder: Path) -> Path:
    """The block set as a file in ``folder``; its path."""
    path = folder / SMALL_SET_FILE
    path.write_text(json.dumps(SMALL_SET))
    return path


def driver_env(extra: dict[str, str] | None = None) -> dict[str, str]:
    """This process's environment without OPENAI_* and RAY_ADDRESS, plus ``extra``."""
    env = {k: v for k, v in os.environ.items() if not k.startswith(("OPENAI_", "RAY_ADDRESS"))}
    return {**env, **(extra or {})}
