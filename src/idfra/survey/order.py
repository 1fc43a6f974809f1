"""Each participant's own order of the pairs, and which of them they see mirrored.

Both follow from the participant's seed (stored with them), so a restarted server serves
the same sequence.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from idfra.survey.pairs import Pair


@dataclass(frozen=True)
class Showing:
    """A pair as one participant sees it."""

    pair: Pair
    swapped: bool  # the pairs file's right image is shown on the left

    @property
    def left_method(self) -> str:
        return self.pair.right_method if self.swapped else self.pair.left_method

    @property
    def right_method(self) -> str:
        return self.pair.left_method if self.swapped else self.pair.right_method

    @property
    def left_key(self) -> str:
        return (self.pair.right if self.swapped else self.pair.left).key

    @property
    def right_key(self) -> str:
        return (self.pair.left if self.swapped else self.pair.right).key

    def method_of(self, choice: str) -> str:
        return self.left_method if choice == "left" else self.right_method


def participant_order(pairs: list[Pair], seed: int, *, swap: bool) -> list[Showing]:
    """The pairs in the participant's order; with ``swap``, each one mirrored by a coin flip."""
    rng = np.random.default_rng(seed)
    permutation = rng.permutation(len(pairs))
    flips = rng.random(len(pairs)) < 0.5
    return [Showing(pairs[int(i)], bool(swap and flips[n])) for n, i in enumerate(permutation)]
