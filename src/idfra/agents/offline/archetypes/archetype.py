"""What an archetype is: a builder, how many variants it has, and its proportions."""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from idfra.agents.offline.scene import Scene

# Places an archetype's blocks in a scene (variant 0 first); raises ``Unbuildable`` when
# its core cannot be built with the scene's blocks.
Builder = Callable[[Scene, int], None]


@dataclass(frozen=True)
class Archetype:
    """A parametric composition the offline Designer can build.

    Attributes:
        name: the archetype's name, as the keyword table spells it.
        build: places the blocks of one variant in a scene.
        variants: how many variants ``build`` knows (0 .. variants - 1).
        proportions: the named sizes and ratios ``build`` reads (a frozen dataclass).
    """

    name: str
    build: Builder
    variants: int
    proportions: object

    def __post_init__(self) -> None:
        if self.variants < 1:
            raise ValueError(
                f"archetype {self.name!r}: expected at least 1 variant, got {self.variants}"
            )
