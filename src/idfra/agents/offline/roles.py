"""Which block types can play which role: shape tests and the pickers archetypes use.

The tests read a block type as it comes (``extents_mm``); the pickers choose the best free
type for a role (a deck, legs, a cube, a post, a beam) from a scene's pool.
"""

from __future__ import annotations

import math

from idfra.agents.offline.orientations import Part
from idfra.agents.offline.scene import Scene
from idfra.blocks import BlockType, Shape

# --- block types by role -------------------------------------------------------------

# Shape ratios, heights against the narrower horizontal side unless said otherwise.
FLAT_RATIO = 0.6  # a slab is at most this tall
UPRIGHT_RATIO = 1.5  # a post is at least this tall against its wider side
CUBE_RATIO = 1.25  # a cube's longest side is at most this times its shortest
BAR_RATIO = 2.5  # a beam or panel is at least this long
EDGE_RATIO = 1.5  # a beam lies below this height, a panel stands above it
COMPACT_RATIO = 2.2  # a block stands well on its own up to this height


def top_area(t: BlockType) -> float:
    x, y, _ = t.extents_mm
    return math.pi * x * x / 4.0 if t.shape is Shape.CYLINDER else x * y


def is_flat(t: BlockType) -> bool:
    """A slab or disc: much thinner than wide (decks, roofs, layers)."""
    x, y, z = t.extents_mm
    return z <= FLAT_RATIO * min(x, y)


def is_upright(t: BlockType) -> bool:
    """A post or pillar: much taller than wide (legs, columns, masts)."""
    x, y, z = t.extents_mm
    return z >= UPRIGHT_RATIO * max(x, y)


def is_cube(t: BlockType) -> bool:
    x, y, z = t.extents_mm
    return t.shape is Shape.CUBOID and max(x, y, z) <= CUBE_RATIO * min(x, y, z)


def is_beam(t: BlockType) -> bool:
    """A long horizontal bar in its own orientation (100x25x25)."""
    x, y, z = t.extents_mm
    return (
        t.shape is Shape.CUBOID
        and max(x, y) >= BAR_RATIO * min(x, y)
        and z <= EDGE_RATIO * min(x, y)
    )


def is_panel(t: BlockType) -> bool:
    """A wall standing on its long edge (140x20x80)."""
    x, y, z = t.extents_mm
    return (
        t.shape is Shape.CUBOID
        and max(x, y) >= BAR_RATIO * min(x, y)
        and z >= EDGE_RATIO * min(x, y)
    )


def is_compact(t: BlockType) -> bool:
    """Stands well on its own: not taller than about twice its narrowest side."""
    x, y, z = t.extents_mm
    return z <= COMPACT_RATIO * min(x, y)


def width(t: BlockType) -> float:
    return max(t.extents_mm[0], t.extents_mm[1])


def thinness(t: BlockType) -> float:
    return min(t.extents_mm[0], t.extents_mm[1])


# leg heights the robot builds well: tall enough to read as legs, short enough to stand
LEG_HEIGHT_RANGE_MM = (30.0, 80.0)
# the leg height preferred, and the short one preferred for wheels and feet
LEG_HEIGHT_MM = 50.0
SHORT_LEG_HEIGHT_MM = 25.0
# legs are at most this share of the narrower side of what they carry
LEG_WIDTH_RATIO = 0.5
# posts (necks, masts, walls) are at most this tall, and best near LEG_HEIGHT_MM
MAX_POST_HEIGHT_MM = 90.0

# --- role pickers ----------------------------------------------------------------------


def pick_deck(
    scene: Scene, *, cuboid_only: bool = False, exclude: tuple[str, ...] = ()
) -> BlockType | None:
    """The biggest flat block: a body, a deck, a roof, a platform."""
    return scene.pool.pick(
        lambda t: (
            is_flat(t) and t.key not in exclude and (not cuboid_only or t.shape is Shape.CUBOID)
        ),
        key=lambda t: (top_area(t), t.shape is Shape.CUBOID),
    )


def pick_legs(
    scene: Scene, n: int, deck: Part | None = None, *, prefer_short: bool = False
) -> BlockType | None:
    """``n`` equal blocks to stand under something: posts first, then cubes and drums."""
    low, high = LEG_HEIGHT_RANGE_MM
    limit = LEG_WIDTH_RATIO * min(deck.dx, deck.dy) if deck is not None else math.inf

    def accept(t: BlockType) -> bool:
        return (
            width(t) <= limit
            and not is_flat(t)
            and not is_beam(t)
            and not is_panel(t)
            and t.extents_mm[2] <= high
        )

    def key(t: BlockType) -> tuple[bool, float, float]:
        z = t.extents_mm[2]
        if prefer_short:
            return (is_cube(t), -abs(z - SHORT_LEG_HEIGHT_MM), thinness(t))
        return (is_upright(t) and z >= low, -abs(z - LEG_HEIGHT_MM), thinness(t))

    return scene.pool.pick(accept, key, n=n)


def pick_cube(
    scene: Scene, *, max_width: float = math.inf, largest: bool = False, n: int = 1
) -> BlockType | None:
    """A cube-like block (a head, a tail, a detail), smallest first unless ``largest``."""

    def key(t: BlockType) -> tuple[bool, float]:
        size = top_area(t) * t.extents_mm[2]
        return (is_cube(t), size if largest else -size)

    return scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and width(t) <= max_width and not is_beam(t),
        key,
        n=n,
    )


def pick_post(scene: Scene, *, max_width: float = math.inf, n: int = 1) -> BlockType | None:
    return scene.pool.pick(
        lambda t: is_upright(t) and width(t) <= max_width and t.extents_mm[2] <= MAX_POST_HEIGHT_MM,
        key=lambda t: (-abs(t.extents_mm[2] - LEG_HEIGHT_MM), thinness(t)),
        n=n,
    )


def pick_beam(scene: Scene, *, max_length: float = math.inf) -> BlockType | None:
    return scene.pool.pick(
        lambda t: is_beam(t) and not is_flat(t) and width(t) <= max_length,
        key=lambda t: width(t),
    )
