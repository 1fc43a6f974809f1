"""The offline designer's workbench: a scene that places blocks exactly, and their pool.

A ``Scene`` places one block at a time at a horizontal position; its height comes from
what is already below (DESIGN §3: the build order is the plan order), and a placement
that the robot could not build well — outside the build area, too tall, resting with
its centre off its support, or closer than ``GAP_MM`` to a neighbour beside it — is
refused with ``Unbuildable``, so archetypes can try a part and go on without it.
"""

from __future__ import annotations

from collections.abc import Callable, Iterable
from dataclasses import dataclass, field
from typing import Any

from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

from idfra.agents.offline.colors import DEFAULT_COLOR, RGBA, ROLE_COLORS, theme_for
from idfra.agents.offline.orientations import Part
from idfra.blocks import BlockSet, BlockType, Shape
from idfra.config import BUILD_AREA_HALF_MM, MIN_CONTACT_AREA_MM2
from idfra.geometry import GROUND, footprint
from idfra.plan import AssemblyPlan, Dimensions, PlacedBlock, Position

# Free space between neighbours side by side: the robot places within ~1-2 mm, and a
# block that touches its neighbour gets knocked by the cup or the block it carries.
GAP_MM = 5.0
# Tops above this make tall, fragile stacks for a suction robot (well below the hard limit).
MAX_TOP_MM = 250.0
# Footprints stay this far inside the build area's edge.
AREA_MARGIN_MM = 1.0
# A block's centre must lie this far inside the hull of what it rests on.
SUPPORT_MARGIN_MM = 3.0
# Heights within this are one level (a block rests on every support at its bottom).
LEVEL_TOL_MM = 0.5


class Unbuildable(Exception):
    """A part of an archetype cannot be built with these blocks here."""


class Pool:
    """How many of each block type are still free."""

    def __init__(self, blockset: BlockSet) -> None:
        self.types = blockset.types
        self._left = {t.key: t.count for t in blockset.types}

    def left(self, t: BlockType) -> int:
        return self._left[t.key]

    def take(self, t: BlockType, n: int = 1) -> None:
        if self._left[t.key] < n:
            raise Unbuildable(f"only {self._left[t.key]} of {t.label} left, need {n}")
        self._left[t.key] -= n

    def give(self, t: BlockType, n: int = 1) -> None:
        self._left[t.key] += n

    def remaining(self) -> list[BlockType]:
        return [t for t in self.types if self._left[t.key] > 0]

    def pick(
        self,
        accept: Callable[[BlockType], bool],
        key: Callable[[BlockType], Any],
        n: int = 1,
    ) -> BlockType | None:
        """The best free type (highest ``key``) that ``accept`` takes, with ``n`` free."""
        found = [t for t in self.types if self._left[t.key] >= n and accept(t)]
        return max(found, key=key) if found else None


# --- the scene -----------------------------------------------------------------------


@dataclass
class Placed:
    part: Part
    x: float
    y: float
    z: float  # centre
    yaw: float
    name: str
    role: str
    color: RGBA
    shape: Polygon = field(repr=False)

    @property
    def bottom(self) -> float:
        return self.z - self.part.dz / 2.0

    @property
    def top(self) -> float:
        return self.z + self.part.dz / 2.0

    def to_block(self) -> PlacedBlock:
        return make_block(self.part, self.x, self.y, self.z, self.yaw, self.name, self.color)


def make_block(
    part: Part, x: float, y: float, z: float | None, yaw: float, name: str, color: RGBA
) -> PlacedBlock:
    if part.shape is Shape.CYLINDER:
        dims = Dimensions(radius=part.dx / 2.0, height=part.dz)
    else:
        dims = Dimensions(x=part.dx, y=part.dy, z=part.dz)
    return PlacedBlock(
        name=name,
        shape=part.shape,
        dimensions=dims,
        color=color,
        position=Position(x=round(x, 3), y=round(y, 3), z=None if z is None else round(z, 3)),
        yaw=yaw,
    )


class Scene:
    """Blocks placed so far, in build order, and the pool they came from."""

    def __init__(self, blockset: BlockSet, target: str) -> None:
        self.blockset = blockset
        self.target = target
        self.pool = Pool(blockset)
        self.placed: list[Placed] = []
        self.theme = theme_for(target)

    def color(self, role: str) -> RGBA:
        return self.theme.get(role) or ROLE_COLORS.get(role, DEFAULT_COLOR)

    def level_under(self, shape: Polygon) -> tuple[float, list[Placed]]:
        """The height a footprint comes to rest at, and the blocks it rests on there."""
        below = [p for p in self.placed if shape.intersection(p.shape).area > MIN_CONTACT_AREA_MM2]
        level = max((p.top for p in below), default=0.0)
        return level, [p for p in below if abs(p.top - level) <= LEVEL_TOL_MM]

    def put(
        self,
        part: Part,
        x: float,
        y: float,
        name: str,
        role: str,
        *,
        yaw: float = 0.0,
        color: RGBA | None = None,
        gap: float = GAP_MM,
        on: Placed | str | None = None,
    ) -> Placed:
        """Place one block (taken from the pool) or raise ``Unbuildable``.

        Args:
            on: what it must rest on (a placed block, or ``GROUND``); anything else refuses.
        """
        if self.pool.left(part.type) < 1:
            raise Unbuildable(f"no {part.type.label} left for the {name}")
        probe = make_block(part, x, y, 0.0, yaw, name, DEFAULT_COLOR)
        shape = footprint(probe)
        limit = BUILD_AREA_HALF_MM - AREA_MARGIN_MM
        minx, miny, maxx, maxy = shape.bounds
        if min(minx, miny) < -limit or max(maxx, maxy) > limit:
            raise Unbuildable(f"the {name} would leave the build area")
        level, supports = self.level_under(shape)
        if on == GROUND and level > LEVEL_TOL_MM:
            raise Unbuildable(f"the {name} would not stand on the table")
        if isinstance(on, Placed) and on not in supports:
            raise Unbuildable(f"the {name} would not rest on the {on.name}")
        if level + part.dz > MAX_TOP_MM:
            raise Unbuildable(f"the {name} would stand too tall")
        if supports:
            region = unary_union([shape.intersection(p.shape) for p in supports]).convex_hull
            inner = region.buffer(-SUPPORT_MARGIN_MM)
            if inner.is_empty or not inner.contains(Point(x, y)):
                raise Unbuildable(f"the {name} would rest off its support")
        bottom, top = level, level + part.dz
        for other in self.placed:
            if min(top, other.top) - max(bottom, other.bottom) <= LEVEL_TOL_MM:
                continue  # not side by side
            if shape.distance(other.shape) < gap:
                raise Unbuildable(f"the {name} would stand too close to the {other.name}")
        self.pool.take(part.type)
        placed = Placed(
            part, x, y, level + part.dz / 2.0, yaw, name, role, color or self.color(role), shape
        )
        self.placed.append(placed)
        return placed

    def try_put(
        self, part: Part, x: float, y: float, name: str, role: str, **kw: Any
    ) -> Placed | None:
        try:
            return self.put(part, x, y, name, role, **kw)
        except Unbuildable:
            return None

    def remove_last(self) -> None:
        placed = self.placed.pop()
        self.pool.give(placed.part.type)

    def plan(self) -> AssemblyPlan:
        return AssemblyPlan(target=self.target, blocks=[p.to_block() for p in self.placed])


def spread(n: int, span: float) -> list[float]:
    """``n`` centres evenly over a span, symmetric about 0."""
    if n <= 1:
        return [0.0]
    step = span / (n - 1)
    return [-span / 2.0 + i * step for i in range(n)]


def first(items: Iterable[BlockType | None]) -> BlockType | None:
    for item in items:
        if item is not None:
            return item
    return None
