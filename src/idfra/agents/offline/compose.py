"""Compositions archetypes share: a deck on legs, a column, a ring on top, ground fill.

Each places blocks through a ``Scene`` and either returns what it placed or raises
``Unbuildable`` when its core cannot be built (``deck_on_legs``); the others place what
fits and skip the rest.
"""

from __future__ import annotations

import math
from collections.abc import Callable

from idfra.agents.offline.orientations import Part, long_x, long_y, native
from idfra.agents.offline.roles import (
    is_beam,
    is_compact,
    is_panel,
    is_upright,
    pick_legs,
    top_area,
    width,
)
from idfra.agents.offline.scene import GAP_MM, LEVEL_TOL_MM, Placed, Scene, Unbuildable
from idfra.blocks import BlockType, Shape
from idfra.config import BUILD_AREA_HALF_MM

# at most this many blocks in a central spire or column
MAX_COLUMN_BLOCKS = 5
MAX_COLUMN_POSTS = 2
# legs stand this far inside the corners of what they carry, so its edge never rests on theirs
LEG_INSET_MM = 3.0
MAX_COLUMN_HEIGHT_MM = 100.0
# a column may rise to this many times its base's width, and widen by this much per block
COLUMN_SLENDERNESS = 4.0
COLUMN_WIDENING = 1.3
# legs stand at least this far beyond half a gap from the middle
LEG_CLEARANCE_MM = 0.5
# a ring stands this far in from the edge of what it stands on
RING_INSET_MM = 4.0
# free table spots: on this grid, this far in from the build area's edge
GROUND_STEP_MM = 5
GROUND_MARGIN_MM = 2.0

# --- composition helpers ----------------------------------------------------------------


def leg_offsets(deck: Part, leg: Part, n: int) -> list[tuple[float, float]]:
    """Where ``n`` legs go under a deck: flush with its corners, never closer than a gap."""
    if n == 1:
        return [(0.0, 0.0)]
    if deck.shape is Shape.CYLINDER:
        radius = deck.dx / 2.0
        half = max(leg.dx, leg.dy) / 2.0
        a = max(
            (radius - half * math.sqrt(2.0)) / math.sqrt(2.0),
            half + GAP_MM / 2.0 + LEG_CLEARANCE_MM,
        )
        if a > radius / math.sqrt(2.0):
            raise Unbuildable("the round top is too small for its legs")
        ox = oy = a
    else:
        ox = max(
            deck.dx / 2.0 - leg.dx / 2.0 - LEG_INSET_MM,
            leg.dx / 2.0 + GAP_MM / 2.0 + LEG_CLEARANCE_MM,
        )
        oy = max(
            deck.dy / 2.0 - leg.dy / 2.0 - LEG_INSET_MM,
            leg.dy / 2.0 + GAP_MM / 2.0 + LEG_CLEARANCE_MM,
        )
        if ox >= deck.dx / 2.0 or (n >= 3 and oy >= deck.dy / 2.0):
            raise Unbuildable("the deck is too small for its legs")
    if n == 2:
        return [(-ox, 0.0), (ox, 0.0)]
    if n == 3:
        return [(-ox, -oy), (-ox, oy), (ox, 0.0)]
    return [(-ox, -oy), (ox, -oy), (-ox, oy), (ox, oy)]


LEG_NAMES = {
    1: ["pedestal"],
    2: ["left leg", "right leg"],
    3: ["rear right leg", "rear left leg", "front leg"],
    4: ["rear right leg", "front right leg", "rear left leg", "front left leg"],
}


def deck_on_legs(
    scene: Scene,
    deck: Part,
    *,
    deck_name: str,
    deck_role: str,
    leg_role: str = "leg",
    leg_names: list[str] | None = None,
    counts: tuple[int, ...] = (4, 2),
    prefer_short: bool = False,
    cx: float = 0.0,
    cy: float = 0.0,
) -> Placed:
    """Legs (as many as the first of ``counts`` that exist) and the deck on them."""
    for n in counts:
        leg_type = pick_legs(scene, n, deck, prefer_short=prefer_short)
        if leg_type is None:
            continue
        leg = long_x(leg_type) if deck.dx >= deck.dy else long_y(leg_type)
        try:
            offsets = leg_offsets(deck, leg, n)
        except Unbuildable:
            continue
        names = leg_names or LEG_NAMES[n]
        placed = 0
        try:
            for (ox, oy), name in zip(offsets, names, strict=False):
                scene.put(leg, cx + ox, cy + oy, name, leg_role)
                placed += 1
            return scene.put(deck, cx, cy, deck_name, deck_role)
        except Unbuildable:
            for _ in range(placed):
                scene.remove_last()
    raise Unbuildable(f"no legs for the {deck_name}")


def column(
    scene: Scene,
    x: float,
    y: float,
    *,
    names: list[str],
    role: str,
    accept: Callable[[BlockType], bool] | None = None,
    max_blocks: int = MAX_COLUMN_BLOCKS,
    roles: list[str] | None = None,
) -> list[Placed]:
    """Stack blocks at (x, y), each no wider than the one below allows, until none fits."""
    placed: list[Placed] = []
    while len(placed) < max_blocks:
        below_width = placed[-1].part.dx if placed else math.inf
        uprights = sum(is_upright(p.part.type) for p in placed)
        height = sum(p.part.dz for p in placed)
        # a slender column is fragile for the robot: cap its height by its base width
        height_cap = (
            max(MAX_COLUMN_HEIGHT_MM, COLUMN_SLENDERNESS * placed[0].part.dx)
            if placed
            else math.inf
        )
        candidates = [
            t
            for t in scene.pool.remaining()
            if (accept is None or accept(t))
            and not is_beam(t)
            and not is_panel(t)
            and width(t) <= COLUMN_WIDENING * below_width
            and not (is_upright(t) and uprights >= MAX_COLUMN_POSTS)
            and height + t.extents_mm[2] <= height_cap
        ]
        # posts first (they make the column read as one), then wide-to-narrow
        candidates.sort(key=lambda t: (not is_upright(t), -top_area(t)))
        step = len(placed)
        name = names[min(step, len(names) - 1)]
        role_now = (roles or [role])[min(step, len(roles or [role]) - 1)]
        for t in candidates:
            got = scene.try_put(native(t), x, y, name, role_now)
            if got is not None:
                placed.append(got)
                break
        else:
            break
    return placed


def ring_on(
    scene: Scene,
    surface: Placed,
    types: list[BlockType],
    *,
    name: str,
    role: str,
    radius: float | None = None,
    count: int = 4,
) -> list[Placed]:
    """Small blocks in a ring on top of a block (candles, fruits, crenellations)."""
    placed: list[Placed] = []
    for t in types:
        part = native(t)
        r = radius or max(
            0.0, min(surface.part.dx, surface.part.dy) / 2.0 - width(t) / 2.0 - RING_INSET_MM
        )
        for k in range(count):
            angle = 2 * math.pi * k / count + math.pi / 4
            x = surface.x + r * math.cos(angle)
            y = surface.y + r * math.sin(angle)
            if scene.pool.left(t) < 1:
                break
            got = scene.try_put(part, x, y, f"{name} {len(placed) + 1}", role)
            if got is not None and abs(got.bottom - surface.top) > LEVEL_TOL_MM:
                scene.remove_last()
                got = None
            if got is not None:
                placed.append(got)
    return placed


def on_ground_free(
    scene: Scene, part: Part, name: str, role: str, *, prefer: tuple[float, float] = (0, 0)
) -> Placed | None:
    """Put a block on the table at the free spot nearest ``prefer``."""
    limit = BUILD_AREA_HALF_MM - max(part.dx, part.dy) / 2.0 - GROUND_MARGIN_MM
    spots = [
        (x, y)
        for x in range(-int(limit), int(limit) + 1, GROUND_STEP_MM)
        for y in range(-int(limit), int(limit) + 1, GROUND_STEP_MM)
    ]
    spots.sort(key=lambda s: (math.dist(s, prefer), abs(s[1]), s[0]))
    for x, y in spots:
        got = scene.try_put(part, float(x), float(y), name, role)
        if got is None:
            continue
        if got.bottom > LEVEL_TOL_MM:
            scene.remove_last()
            continue
        return got
    return None


def fill_ground(scene: Scene, want: int) -> None:
    """Ornaments on the table around the structure until the scene has ``want`` blocks."""
    while len(scene.placed) < want:
        free = [t for t in scene.pool.remaining() if is_compact(t) or is_upright(t)]
        free.sort(key=lambda t: (-(is_compact(t)), top_area(t)))
        for t in free:
            if on_ground_free(scene, native(t), f"stone {len(scene.placed) + 1}", "detail"):
                break
        else:
            return
