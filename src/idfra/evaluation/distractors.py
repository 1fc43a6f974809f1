"""The distractor names of the recognition test (paper §IV-B, after Blox-Net).

The pool holds everyday objects of the kinds the paper's targets come from (animals, buildings
and landmarks, furniture, vehicles, food, household things, ...), so a distractor is a
plausible answer, not an absurd one. Unlike the authors' script (reference §9, item 40), the
target never appears among its own distractors, nor does a synonym of it or a name that
contains it or is contained in it ("tower" for "Eiffel Tower"): such a name would be a second
right answer.
"""

from __future__ import annotations

import re
from typing import TYPE_CHECKING

from idfra.errors import InputError

if TYPE_CHECKING:
    import numpy as np

OBJECT_POOL: dict[str, tuple[str, ...]] = {
    "animals": (
        "giraffe", "elephant", "zebra", "lion", "horse", "camel", "sheep", "cow", "dog", "cat",
        "rabbit", "kangaroo", "dinosaur", "snake", "turtle", "duck", "penguin", "owl",
    ),
    "sea life": ("shark", "whale", "dolphin", "octopus", "crab", "starfish", "jellyfish"),
    "buildings and landmarks": (
        "house", "castle", "Taj Mahal", "Eiffel Tower", "Leaning Tower of Pisa", "pyramid",
        "lighthouse", "windmill", "temple", "church", "skyscraper", "barn", "igloo", "bridge",
        "arch", "gate", "well", "fountain",
    ),
    "furniture": (
        "sofa", "chair", "table", "dining table set", "bed", "bookshelf", "desk", "stool",
        "bench", "wardrobe", "side table", "lamp", "ceiling fan", "piano", "cabinet",
    ),
    "vehicles": (
        "car", "truck", "bus", "train", "ship", "sailboat", "airplane", "helicopter",
        "bicycle", "rocket", "tractor", "submarine", "tank",
    ),
    "food": ("burger", "wedding cake", "sandwich", "ice cream cone", "donut", "pizza"),
    "household and tools": (
        "filament roll", "robot", "cup", "teapot", "vase", "clock", "television", "camera",
        "guitar", "drum", "trophy", "hammer", "umbrella", "bottle",
    ),
    "nature and scenes": ("tree", "jungle", "mountain", "flower", "mushroom", "snowman"),
}  # fmt: skip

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
