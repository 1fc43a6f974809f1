"""The human survey's pairs: per target and run, both methods' selected renders side by side.

``results/survey/pairs.json``:
    {"pairs": [{"id": str, "target": str, "run": int,
                "left": {"method": str, "image": "relative/path.png"}, "right": {...}}]}
with the images copied beside it (paths relative to the survey folder) and left/right drawn
from the spec's seed. A pair whose two renders are the same bytes would show a participant one
picture twice: it is reported and left out, unless ``allow_identical``.
"""

from __future__ import annotations

import filecmp
import shutil
import zlib
from collections.abc import Callable, Sequence
from pathlib import Path
from typing import Any

import numpy as np

from idfra.experiment.results.designs import Design
from idfra.storage import make_dirs, slugify, write_json_atomic

SURVEY_DIR = "survey"
PAIRS_FILE = "pairs.json"
IMAGES_DIR = "images"
PAIRED_METHODS = ("idfra", "bloxnet")


def left_first(seed: int, target: str, run: int) -> bool:
    """Whether IDfRA goes on the left for this pair (a fair coin from the seed)."""
    stream = [seed, zlib.crc32(slugify(target).encode("utf-8")), run]
    return bool(np.random.default_rng(stream).random() < 0.5)


def survey_pairs(
    designs: Sequence[Design],
    results: Path,
    *,
    seed: int,
    allow_identical: bool = False,
    say: Callable[[str], None] = lambda message: None,
) -> dict[str, Any]:
    """Copy the renders and write pairs.json; returns its object."""
    folder = results / SURVEY_DIR
    by_key = {(d.method, d.target, d.run): d for d in designs}
    pairs = []
    seen: set[tuple[str, int]] = set()
    for design in designs:
        key = (design.target, design.run)
        if key in seen:
            continue
        seen.add(key)
        both = [by_key.get((m, design.target, design.run)) for m in PAIRED_METHODS]
        if any(d is None for d in both):
            continue
        pair_id = f"{slugify(design.target)}-{design.run}"
        renders = [d.render for d in both if d is not None]
        if filecmp.cmp(renders[0], renders[1], shallow=False):
            kept = "kept (--allow-identical)" if allow_identical else "left out"
            say(
                f"warning: survey pair {pair_id}: both methods' renders are byte-identical "
                f"({renders[0].name}, {renders[1].name}); {kept}"
            )
            if not allow_identical:
                continue
        sides = []
        for method, chosen in zip(PAIRED_METHODS, both, strict=True):
            assert chosen is not None
            name = f"{slugify(design.target)}-{design.run}-{method}.png"
            make_dirs(folder / IMAGES_DIR)
            shutil.copyfile(chosen.render, folder / IMAGES_DIR / name)
            sides.append({"method": method, "image": f"{IMAGES_DIR}/{name}"})
        if not left_first(seed, design.target, design.run):
            sides.reverse()
        pairs.append(
            {
                "id": pair_id,
                "target": design.target,
                "run": design.run,
                "left": sides[0],
                "right": sides[1],
            }
        )
    value = {"pairs": pairs}
    write_json_atomic(folder / PAIRS_FILE, value)
    return value
