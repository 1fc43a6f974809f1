"""The distractor names of the recognition test (paper §IV-B, after Blox-Net).

The pool (``data/distractors.json``, about 200 names) holds the paper's 15 targets and objects
grouped by themes related to them (savanna and farm animals, sea life, landmarks, buildings,
furniture, instruments, appliances, machines, vehicles, boats, food, nature, ...), as the
paper asked GPT-4o for 200 related objects: a distractor is a plausible answer, not an absurd
one. Unlike the authors' script (reference §9, item 40), the
target never appears among its own distractors, nor does a synonym of it or a name that
contains it or is contained in it ("tower" for "Eiffel Tower"): such a name would be a second
right answer.
"""

from __future__ import annotations

import json
import re
from importlib import resources
from typing import TYPE_CHECKING

from idfra.errors import InputError

if TYPE_CHECKING:
    import numpy as np

POOL_FILE = "distractors.json"  # package data beside this module, in data/


def load_pool() -> dict[str, tuple[str, ...]]:
    """The pool from its package data file: theme -> names (about 200, in file order)."""
    text = resources.files("idfra.evaluation").joinpath("data", POOL_FILE).read_text("utf-8")
    themes = json.loads(text)["themes"]
    return {theme: tuple(names) for theme, names in themes.items()}


OBJECT_POOL: dict[str, tuple[str, ...]] = load_pool()

# names that mean the same thing; each group is excluded whole when one of it is the target
SYNONYMS: tuple[frozenset[str], ...] = (
    frozenset({"sofa", "couch", "settee"}),
    frozenset({"burger", "hamburger", "cheeseburger"}),
    frozenset({"ship", "boat", "sailboat"}),
    frozenset({"airplane", "aeroplane", "plane", "jet"}),
    frozenset({"car", "automobile"}),
    frozenset({"television", "tv"}),
    frozenset({"bicycle", "bike"}),
    frozenset({"jungle", "rainforest", "forest"}),
    frozenset({"wardrobe", "closet"}),
    frozenset({"cabinet", "cupboard"}),
    frozenset({"bookshelf", "bookcase"}),
    frozenset({"donut", "doughnut"}),
    frozenset({"temple", "shrine"}),
    frozenset({"side table", "end table", "nightstand"}),
    frozenset({"cup", "mug"}),
    frozenset({"rabbit", "bunny"}),
    frozenset({"skyscraper", "tower block"}),
    frozenset({"house", "cottage"}),
)


def all_names() -> list[str]:
    """Every pool name, in pool order."""
    return [name for group in OBJECT_POOL.values() for name in group]


def normalise(name: str) -> str:
    """Lower case, words separated by one space, no punctuation."""
    return " ".join(re.findall(r"[a-z0-9]+", name.casefold()))


def _words(name: str) -> set[str]:
    # a trailing plural "s" does not make a different object ("giraffes" is "giraffe")
    return {w[:-1] if len(w) > 3 and w.endswith("s") else w for w in normalise(name).split()}


def related(name: str, target: str) -> bool:
    """Whether ``name`` would also be a right answer for ``target`` (case-insensitive)."""
    a, b = normalise(name), normalise(target)
    if not a or not b or a == b:
        return True
    if any(a in group and b in group for group in SYNONYMS):
        return True
    wa, wb = _words(name), _words(target)
    return wa <= wb or wb <= wa


def distractor_pool(target: str) -> list[str]:
    """The pool names that may stand beside ``target``."""
    return [name for name in all_names() if not related(name, target)]


def sample_candidates(target: str, k: int, rng: np.random.Generator) -> list[str]:
    """``k`` distractors drawn without replacement, shuffled together with ``target``.

    Raises:
        InputError: the target is empty, or the pool has fewer than ``k`` usable names.
    """
    if not normalise(target):
        raise InputError("--target is empty: name the object the image should show")
    pool = distractor_pool(target)
    if not 1 <= k <= len(pool):
        raise InputError(f"--distractors must be 1..{len(pool)} for {target!r}, got {k}")
    chosen = [pool[i] for i in rng.choice(len(pool), size=k, replace=False)]
    names = [*chosen, target]
    return [names[i] for i in rng.permutation(len(names))]
