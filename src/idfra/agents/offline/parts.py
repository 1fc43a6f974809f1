"""The offline designer's workbench: blocks by role, a scene that places them exactly.

A ``Scene`` places one block at a time at a horizontal position; its height comes from
what is already below (DESIGN §3: the build order is the plan order), and a placement
that the robot could not build well — outside the build area, too tall, resting with
its centre off its support, or closer than ``GAP_MM`` to a neighbour beside it — is
refused with ``Unbuildable``, so archetypes can try a part and go on without it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Iterable
from dataclasses import dataclass, field

from shapely.geometry import Point, Polygon
from shapely.ops import unary_union

from idfra.agents.offline.keywords import normalise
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

RGBA = tuple[float, float, float, float]


class Unbuildable(Exception):
    """A part of an archetype cannot be built with these blocks here."""


# --- block types by role -------------------------------------------------------------


def top_area(t: BlockType) -> float:
    x, y, _ = t.extents_mm
    return math.pi * x * x / 4.0 if t.shape is Shape.CYLINDER else x * y


def is_flat(t: BlockType) -> bool:
    """A slab or disc: much thinner than wide (decks, roofs, layers)."""
    x, y, z = t.extents_mm
    return z <= 0.6 * min(x, y)


def is_upright(t: BlockType) -> bool:
    """A post or pillar: much taller than wide (legs, columns, masts)."""
    x, y, z = t.extents_mm
    return z >= 1.5 * max(x, y)


def is_cube(t: BlockType) -> bool:
    x, y, z = t.extents_mm
    return t.shape is Shape.CUBOID and max(x, y, z) <= 1.25 * min(x, y, z)


def is_beam(t: BlockType) -> bool:
    """A long horizontal bar in its own orientation (100x25x25)."""
    x, y, z = t.extents_mm
    return t.shape is Shape.CUBOID and max(x, y) >= 2.5 * min(x, y) and z <= 1.5 * min(x, y)


def is_panel(t: BlockType) -> bool:
    """A wall standing on its long edge (140x20x80)."""
    x, y, z = t.extents_mm
    return t.shape is Shape.CUBOID and max(x, y) >= 2.5 * min(x, y) and z >= 1.5 * min(x, y)


def is_compact(t: BlockType) -> bool:
    """Stands well on its own: not taller than about twice its narrowest side."""
    x, y, z = t.extents_mm
    return z <= 2.2 * min(x, y)


def width(t: BlockType) -> float:
    return max(t.extents_mm[0], t.extents_mm[1])


def thinness(t: BlockType) -> float:
    return min(t.extents_mm[0], t.extents_mm[1])


@dataclass(frozen=True)
class Part:
    """A block type in the orientation a plan asks for (``dims`` = extents x, y, z)."""

    type: BlockType
    dims: tuple[float, float, float]

    @property
    def shape(self) -> Shape:
        return self.type.shape

    @property
    def dx(self) -> float:
        return self.dims[0]

    @property
    def dy(self) -> float:
        return self.dims[1]

    @property
    def dz(self) -> float:
        return self.dims[2]

    @property
    def reoriented(self) -> bool:
        return abs(self.dims[2] - self.type.extents_mm[2]) > 1e-6

    def turned(self) -> Part:
        """The same block turned 90° about z (no re-orientation for the robot)."""
        return Part(self.type, (self.dims[1], self.dims[0], self.dims[2]))


def native(t: BlockType) -> Part:
    return Part(t, t.extents_mm)


def long_x(t: BlockType) -> Part:
    """Upright as it comes, its longer horizontal side along x."""
    x, y, z = t.extents_mm
    return Part(t, (max(x, y), min(x, y), z))


def long_y(t: BlockType) -> Part:
    x, y, z = t.extents_mm
    return Part(t, (min(x, y), max(x, y), z))


def laid_long_x(t: BlockType) -> Part:
    """A cuboid laid down on its largest face, its longest side along x (re-orientation)."""
    a, b, c = sorted(t.extents_mm, reverse=True)
    return Part(t, (a, b, c))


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
        key: Callable[[BlockType], object],
        n: int = 1,
    ) -> BlockType | None:
        """The best free type (highest ``key``) that ``accept`` takes, with ``n`` free."""
        found = [t for t in self.types if self._left[t.key] >= n and accept(t)]
        return max(found, key=key) if found else None  # type: ignore[arg-type, return-value]


# --- colours -------------------------------------------------------------------------

ROLE_COLORS: dict[str, RGBA] = {
    "leg": (0.45, 0.30, 0.18, 1.0),
    "body": (0.80, 0.60, 0.35, 1.0),
    "neck": (0.80, 0.60, 0.35, 1.0),
    "head": (0.70, 0.50, 0.30, 1.0),
    "tail": (0.55, 0.38, 0.22, 1.0),
    "detail": (0.90, 0.85, 0.70, 1.0),
    "base": (0.55, 0.55, 0.58, 1.0),
    "platform": (0.60, 0.58, 0.55, 1.0),
    "column": (0.75, 0.72, 0.68, 1.0),
    "spire": (0.85, 0.80, 0.70, 1.0),
    "top": (0.90, 0.30, 0.25, 1.0),
    "wall": (0.93, 0.87, 0.72, 1.0),
    "roof": (0.70, 0.22, 0.18, 1.0),
    "chimney": (0.55, 0.25, 0.20, 1.0),
    "door": (0.45, 0.28, 0.15, 1.0),
    "deck": (0.62, 0.45, 0.30, 1.0),
    "pier": (0.50, 0.50, 0.52, 1.0),
    "rail": (0.80, 0.35, 0.20, 1.0),
    "layer": (0.85, 0.65, 0.40, 1.0),
    "hull": (0.15, 0.25, 0.45, 1.0),
    "cabin": (0.95, 0.95, 0.95, 1.0),
    "mast": (0.55, 0.40, 0.25, 1.0),
    "funnel": (0.85, 0.20, 0.15, 1.0),
    "wheel": (0.12, 0.12, 0.12, 1.0),
    "chassis": (0.80, 0.15, 0.15, 1.0),
    "torso": (0.60, 0.62, 0.68, 1.0),
    "arm": (0.50, 0.52, 0.58, 1.0),
    "dome": (0.96, 0.96, 0.93, 1.0),
    "minaret": (0.93, 0.93, 0.90, 1.0),
    "seat": (0.35, 0.45, 0.70, 1.0),
    "backrest": (0.30, 0.40, 0.65, 1.0),
    "cushion": (0.85, 0.80, 0.60, 1.0),
    "hub": (0.30, 0.30, 0.32, 1.0),
    "blade": (0.62, 0.45, 0.28, 1.0),
    "ground": (0.40, 0.60, 0.30, 1.0),
    "trunk": (0.45, 0.30, 0.15, 1.0),
    "canopy": (0.20, 0.55, 0.20, 1.0),
    "fruit": (0.90, 0.40, 0.15, 1.0),
    "keys": (0.97, 0.97, 0.97, 1.0),
    "fin": (0.45, 0.50, 0.58, 1.0),
}
DEFAULT_COLOR: RGBA = (0.65, 0.65, 0.65, 1.0)

# target keyword -> role colours that make it read as that thing
THEMES: dict[str, dict[str, RGBA]] = {
    "giraffe": {r: (0.95, 0.72, 0.25, 1.0) for r in ("leg", "body", "neck", "head", "tail")}
    | {"detail": (0.55, 0.33, 0.12, 1.0)},
    "sheep": {
        "body": (0.96, 0.96, 0.93, 1.0),
        "detail": (0.99, 0.99, 0.97, 1.0),
        "leg": (0.15, 0.15, 0.15, 1.0),
        "head": (0.18, 0.18, 0.18, 1.0),
        "neck": (0.18, 0.18, 0.18, 1.0),
        "tail": (0.95, 0.95, 0.92, 1.0),
    },
    "dragon": {r: (0.20, 0.60, 0.25, 1.0) for r in ("leg", "body", "neck", "head", "tail")},
    "shark": {r: (0.50, 0.56, 0.64, 1.0) for r in ("body", "fin", "head", "tail", "detail")}
    | {"leg": (0.20, 0.35, 0.60, 1.0)},
    "robot": {"head": (0.75, 0.78, 0.82, 1.0), "leg": (0.40, 0.42, 0.48, 1.0)},
    "eiffel": {r: (0.45, 0.36, 0.28, 1.0) for r in ("leg", "platform", "column", "spire", "top")},
    "burger": {},
    "cake": {"layer": (0.98, 0.90, 0.85, 1.0), "detail": (0.95, 0.30, 0.40, 1.0)},
    "taj": {r: (0.96, 0.96, 0.93, 1.0) for r in ("base", "wall", "roof", "dome", "minaret")},
    "jungle": {"ground": (0.35, 0.55, 0.20, 1.0)},
    "piano": {
        "body": (0.08, 0.08, 0.08, 1.0),
        "leg": (0.10, 0.10, 0.10, 1.0),
        "detail": (0.10, 0.10, 0.10, 1.0),
        "seat": (0.25, 0.15, 0.10, 1.0),
    },
    "ceiling fan": {"blade": (0.55, 0.38, 0.22, 1.0), "hub": (0.85, 0.85, 0.80, 1.0)},
    "couch": {"seat": (0.55, 0.20, 0.20, 1.0), "backrest": (0.50, 0.18, 0.18, 1.0)},
}

# the layers of a burger, bottom to top
BURGER_LAYERS: list[tuple[str, RGBA]] = [
    ("bottom bun", (0.85, 0.62, 0.30, 1.0)),
    ("patty", (0.40, 0.22, 0.12, 1.0)),
    ("cheese", (0.98, 0.80, 0.15, 1.0)),
    ("lettuce", (0.35, 0.70, 0.25, 1.0)),
    ("tomato", (0.85, 0.15, 0.12, 1.0)),
    ("second patty", (0.38, 0.20, 0.10, 1.0)),
    ("onion", (0.92, 0.88, 0.92, 1.0)),
    ("pickles", (0.40, 0.55, 0.20, 1.0)),
    ("sauce", (0.80, 0.30, 0.10, 1.0)),
]
BUN_TOP: RGBA = (0.88, 0.65, 0.32, 1.0)


def theme_for(target: str) -> dict[str, RGBA]:
    text = normalise(target)  # as the keyword table reads it: "Ceiling-Fan" is a ceiling fan
    for keyword, theme in THEMES.items():
        if keyword in text:
            return theme
    return {}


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

    def try_put(self, part: Part, x: float, y: float, name: str, role: str, **kw) -> Placed | None:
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
