"""Parametric archetypes: recognisable compositions built from whatever blocks exist.

Each archetype picks block types by role and size (the biggest flat slab as a body, a
deck or a roof; tall thin blocks as legs and columns; cubes as heads and details;
cylinders as domes, layers and trunks), places the core structure first and ornaments
after it, and skips an ornament it cannot place. It raises ``Unbuildable`` only when its
core cannot be built. Coordinates: x is the long axis (an animal faces +x), y the depth,
the origin the centre of the build area.
"""

from __future__ import annotations

import contextlib
import math
from collections.abc import Callable

from idfra.agents.offline.parts import (
    BUN_TOP,
    BURGER_LAYERS,
    GAP_MM,
    GROUND,
    Part,
    Placed,
    Scene,
    Unbuildable,
    is_beam,
    is_compact,
    is_cube,
    is_flat,
    is_panel,
    is_upright,
    laid_long_x,
    long_x,
    long_y,
    native,
    spread,
    thinness,
    top_area,
    width,
)
from idfra.blocks import BlockType, Shape
from idfra.config import BUILD_AREA_HALF_MM

Builder = Callable[[Scene, int], None]

# leg heights the robot builds well: tall enough to read as legs, short enough to stand
LEG_HEIGHT_RANGE_MM = (30.0, 80.0)
# at most this many blocks in a central spire or column
MAX_COLUMN_BLOCKS = 5
MAX_COLUMN_POSTS = 2
# legs stand this far inside the corners of what they carry, so its edge never rests on theirs
LEG_INSET_MM = 3.0
MAX_COLUMN_HEIGHT_MM = 100.0
# a seat at least this thick goes straight on the table
THICK_SEAT_MM = 20.0


# --- role pickers ----------------------------------------------------------------------


def pick_deck(scene: Scene, *, cuboid_only: bool = False, exclude: tuple = ()) -> BlockType | None:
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
    limit = 0.5 * min(deck.dx, deck.dy) if deck is not None else math.inf

    def accept(t: BlockType) -> bool:
        return (
            width(t) <= limit
            and not is_flat(t)
            and not is_beam(t)
            and not is_panel(t)
            and t.extents_mm[2] <= high
        )

    def key(t: BlockType) -> tuple:
        z = t.extents_mm[2]
        if prefer_short:
            return (is_cube(t), -abs(z - 25.0), thinness(t))
        return (is_upright(t) and z >= low, -abs(z - 50.0), thinness(t))

    return scene.pool.pick(accept, key, n=n)


def pick_cube(
    scene: Scene, *, max_width: float = math.inf, largest: bool = False, n: int = 1
) -> BlockType | None:
    """A cube-like block (a head, a tail, a detail), smallest first unless ``largest``."""

    def key(t: BlockType) -> tuple:
        size = top_area(t) * t.extents_mm[2]
        return (is_cube(t), size if largest else -size)

    return scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and width(t) <= max_width and not is_beam(t),
        key,
        n=n,
    )


def pick_post(scene: Scene, *, max_width: float = math.inf, n: int = 1) -> BlockType | None:
    return scene.pool.pick(
        lambda t: is_upright(t) and width(t) <= max_width and t.extents_mm[2] <= 90,
        key=lambda t: (-abs(t.extents_mm[2] - 50.0), thinness(t)),
        n=n,
    )


def pick_beam(scene: Scene, *, max_length: float = math.inf) -> BlockType | None:
    return scene.pool.pick(
        lambda t: is_beam(t) and not is_flat(t) and width(t) <= max_length,
        key=lambda t: width(t),
    )


# --- composition helpers ----------------------------------------------------------------


def leg_offsets(deck: Part, leg: Part, n: int) -> list[tuple[float, float]]:
    """Where ``n`` legs go under a deck: flush with its corners, never closer than a gap."""
    if n == 1:
        return [(0.0, 0.0)]
    if deck.shape is Shape.CYLINDER:
        radius = deck.dx / 2.0
        half = max(leg.dx, leg.dy) / 2.0
        a = max((radius - half * math.sqrt(2.0)) / math.sqrt(2.0), half + GAP_MM / 2.0 + 0.5)
        if a > radius / math.sqrt(2.0):
            raise Unbuildable("the round top is too small for its legs")
        ox = oy = a
    else:
        ox = max(deck.dx / 2.0 - leg.dx / 2.0 - LEG_INSET_MM, leg.dx / 2.0 + GAP_MM / 2.0 + 0.5)
        oy = max(deck.dy / 2.0 - leg.dy / 2.0 - LEG_INSET_MM, leg.dy / 2.0 + GAP_MM / 2.0 + 0.5)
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
        height_cap = max(MAX_COLUMN_HEIGHT_MM, 4.0 * placed[0].part.dx) if placed else math.inf
        candidates = [
            t
            for t in scene.pool.remaining()
            if (accept is None or accept(t))
            and not is_beam(t)
            and not is_panel(t)
            and width(t) <= 1.3 * below_width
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
        r = radius or max(0.0, min(surface.part.dx, surface.part.dy) / 2.0 - width(t) / 2.0 - 4)
        for k in range(count):
            angle = 2 * math.pi * k / count + math.pi / 4
            x = surface.x + r * math.cos(angle)
            y = surface.y + r * math.sin(angle)
            if scene.pool.left(t) < 1:
                break
            got = scene.try_put(part, x, y, f"{name} {len(placed) + 1}", role)
            if got is not None and abs(got.bottom - surface.top) > 0.5:
                scene.remove_last()
                got = None
            if got is not None:
                placed.append(got)
    return placed


def on_ground_free(
    scene: Scene, part: Part, name: str, role: str, *, prefer: tuple[float, float] = (0, 0)
) -> Placed | None:
    """Put a block on the table at the free spot nearest ``prefer``."""
    limit = BUILD_AREA_HALF_MM - max(part.dx, part.dy) / 2.0 - 2.0
    spots = [
        (x, y)
        for x in range(-int(limit), int(limit) + 1, 5)
        for y in range(-int(limit), int(limit) + 1, 5)
    ]
    spots.sort(key=lambda s: (math.dist(s, prefer), abs(s[1]), s[0]))
    for x, y in spots:
        got = scene.try_put(part, float(x), float(y), name, role)
        if got is None:
            continue
        if got.bottom > 0.5:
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


def _target_has(scene: Scene, *words: str) -> bool:
    text = scene.target.lower()
    return any(w in text for w in words)


# --- archetypes ---------------------------------------------------------------------------


def quadruped(scene: Scene, variant: int) -> None:
    """Four legs, a body, a neck and head at the front, a tail at the back."""
    body_type = pick_deck(scene, cuboid_only=True) or pick_deck(scene) or pick_beam(scene)
    if body_type is None:
        raise Unbuildable("no block for a body")
    body = long_x(body_type)
    counts = (4, 2) if variant == 0 else (2, 4)
    trunk = deck_on_legs(
        scene, body, deck_name="body", deck_role="body", counts=counts, prefer_short=variant == 2
    )
    long_neck = _target_has(
        scene, "giraffe", "camel", "llama", "alpaca", "dino", "dragon", "ostrich"
    )
    half = body.dx / 2.0
    head_at = half - 14.0  # front end of the body
    neck: list[Placed] = []
    post = pick_post(scene, max_width=min(body.dx, body.dy) * 0.45) if long_neck else None
    if post is not None:
        x = half - width(post) / 2.0
        got = scene.try_put(native(post), x, 0.0, "neck", "neck")
        if got is not None:
            neck.append(got)
            head_at = x
    cube = pick_cube(scene, max_width=min(body.dx, body.dy) * 0.45)
    if cube is not None:
        x = neck[-1].x if neck else half - width(cube) / 2.0
        for name, role in (
            (("upper neck", "neck"), ("head", "head"))
            if neck or long_neck
            else (
                ("neck", "neck"),
                ("head", "head"),
            )
        ):
            t = pick_cube(scene, max_width=min(body.dx, body.dy) * 0.45)
            if t is None:
                break
            got = scene.try_put(native(t), x, 0.0, name, role)
            if got is None:
                break
            neck.append(got)
        head_at = x
    tail = pick_cube(scene, max_width=min(body.dx, body.dy) * 0.45)
    tail_x = -half
    if tail is not None:
        tail_x = -half + width(tail) / 2.0
        got = scene.try_put(native(tail), tail_x, 0.0, "tail", "tail", on=trunk)
        if got is None:
            tail_x = -half
    # details along the back, between the tail and the neck
    names = ["wool", "hump", "saddle"] if _target_has(scene, "sheep", "lamb") else ["spot"]
    for k in range(2):
        t = pick_cube(scene, max_width=min(body.dx, body.dy) * 0.45)
        if t is None:
            break
        mid = (tail_x + head_at) / 2.0
        for y in (0.0,) if k == 0 else (body.dy / 4.0, -body.dy / 4.0):
            if scene.try_put(
                native(t), mid, y, f"{names[k % len(names)]} {k + 1}", "detail", on=trunk
            ):
                break
    del trunk


def tower(scene: Scene, variant: int) -> None:
    """A platform on four legs (or a plinth), a second crossing platform, a tapering spire."""
    deck_type = pick_deck(scene)
    base: Placed | None = None
    if deck_type is not None:
        deck = long_x(deck_type)
        if variant == 0:
            try:
                base = deck_on_legs(
                    scene, deck, deck_name="first platform", deck_role="platform", counts=(4,)
                )
            except Unbuildable:
                base = None
        if base is None:
            base = scene.put(deck, 0.0, 0.0, "base", "base")
        second = pick_deck(scene)
        if second is not None and top_area(second) <= top_area(deck_type) * 1.05:
            part = long_y(second) if second.key == deck_type.key else long_x(second)
            scene.try_put(part, 0.0, 0.0, "second platform", "platform")
    spire = column(
        scene,
        0.0,
        0.0,
        names=["shaft", "upper shaft", "lantern", "spire", "tip"],
        role="column",
        roles=["column", "column", "spire", "spire", "top"],
        accept=lambda t: not is_flat(t) or width(t) <= 60,
    )
    if not spire and base is None:
        raise Unbuildable("nothing to build a tower from")


def table(scene: Scene, variant: int) -> None:
    """A top on legs; for a set, seats around it; small things on the top."""
    top_type = pick_deck(scene)
    if top_type is None:
        raise Unbuildable("no table top")
    top = long_x(top_type)
    counts = (4, 3, 2, 1) if variant == 0 else (2, 1, 4)
    board = deck_on_legs(scene, top, deck_name="table top", deck_role="deck", counts=counts)
    with_seats = _target_has(scene, "set", "dining", "dinner", "chairs", "conference", "picnic")
    if with_seats or variant > 0:
        spots = [
            (0.0, -(top.dy / 2.0 + GAP_MM + 20.0)),
            (0.0, top.dy / 2.0 + GAP_MM + 20.0),
            (-(top.dx / 2.0 + GAP_MM + 20.0), 0.0),
            (top.dx / 2.0 + GAP_MM + 20.0, 0.0),
        ]
        for k, (x, y) in enumerate(spots):
            seat = pick_cube(scene, max_width=40.0) or pick_cube(scene)
            if seat is None:
                break
            part = native(seat)
            sx = x + (math.copysign(part.dx / 2.0 - 20.0, x) if x else 0.0)
            sy = y + (math.copysign(part.dy / 2.0 - 20.0, y) if y else 0.0)
            scene.try_put(part, sx, sy, f"chair {k + 1}", "seat", on=GROUND)
        bench = pick_beam(scene, max_length=top.dx + 30)
        if bench is not None:
            part = long_x(bench)
            y = -(top.dy / 2.0 + GAP_MM + 40.0 + GAP_MM + part.dy / 2.0)
            scene.try_put(part, 0.0, y, "bench", "seat", on=GROUND)
    # a vase or a lamp in the middle of the top
    small = pick_cube(scene, max_width=min(top.dx, top.dy) * 0.5)
    if small is not None:
        scene.try_put(native(small), board.x, board.y, "centrepiece", "detail", on=board)


def house(scene: Scene, variant: int) -> None:
    """Four corner walls, a door, a roof with a ridge and a chimney."""
    roof_type = pick_deck(scene)
    if roof_type is None:
        raise Unbuildable("no roof")
    roof = long_x(roof_type)
    leg_names = ["back left wall", "front left wall", "back right wall", "front right wall"]
    if variant == 0:
        wall = pick_post(scene, max_width=min(roof.dx, roof.dy) * 0.45, n=4)
        if wall is not None and wall.extents_mm[2] >= 35:
            offsets = leg_offsets(roof, native(wall), 4)
            for (x, y), name in zip(offsets, leg_names, strict=True):
                scene.put(native(wall), x, y, name, "wall")
            door = pick_cube(scene, max_width=35.0)
            if door is not None and door.extents_mm[2] < wall.extents_mm[2] - 5:
                scene.try_put(native(door), 0.0, offsets[0][1], "door", "door", on=GROUND)
            scene.put(roof, 0.0, 0.0, "roof", "roof")
        else:
            raise Unbuildable("no walls")
    else:
        deck_on_legs(
            scene,
            roof,
            deck_name="roof",
            deck_role="roof",
            leg_role="wall",
            leg_names=leg_names,
            counts=(4, 2),
        )
    ridge = pick_beam(scene, max_length=roof.dx + 15)
    ridge_half = 0.0
    if ridge is not None and scene.try_put(long_x(ridge), 0.0, 0.0, "ridge", "roof"):
        ridge_half = long_x(ridge).dy / 2.0
    chimney = pick_cube(scene, max_width=30.0) or pick_post(scene, max_width=30.0)
    if chimney is not None:
        part = native(chimney)
        x = roof.dx / 2.0 - part.dx / 2.0 - 6.0
        for y in (ridge_half + GAP_MM + part.dy / 2.0 + 1.0, roof.dy / 4.0, 0.0):
            if scene.try_put(part, x, y, "chimney", "chimney"):
                break
    # a path of stepping stones to the door
    for k in range(2):
        stone = pick_cube(scene, max_width=30.0)
        if stone is None:
            break
        y = -(roof.dy / 2.0 + GAP_MM + width(stone) / 2.0 + k * (width(stone) + GAP_MM + 3))
        scene.try_put(native(stone), 0.0, y, f"path stone {k + 1}", "detail", on=GROUND)


def bridge(scene: Scene, variant: int) -> None:
    """Piers, a deck across them, a railing and lamp posts."""
    deck_type = pick_deck(scene) or pick_beam(scene)
    if deck_type is None:
        raise Unbuildable("no deck")
    deck = long_x(deck_type)
    counts = (4, 2) if variant == 0 else (2, 4)
    board = deck_on_legs(
        scene,
        deck,
        deck_name="deck",
        deck_role="deck",
        leg_role="pier",
        leg_names=None,
        counts=counts,
    )
    rail = pick_beam(scene, max_length=deck.dx + 20)
    if rail is not None:
        part = long_x(rail)
        y = -(deck.dy / 2.0 - part.dy / 2.0)
        if deck.dy >= 2 * part.dy + GAP_MM:
            scene.try_put(part, 0.0, board.y + y, "railing", "rail", on=board)
    for k, x in enumerate((-deck.dx / 2.0, deck.dx / 2.0)):
        lamp = pick_post(scene, max_width=30) or pick_cube(scene, max_width=30)
        if lamp is None:
            break
        part = native(lamp)
        lx = x - math.copysign(part.dx / 2.0 + 2.0, x)
        ly = deck.dy / 2.0 - part.dy / 2.0 - 2.0
        if scene.try_put(part, lx, ly, f"lamp post {k + 1}", "column", on=board) is None:
            scene.try_put(part, lx, 0.0, f"lamp post {k + 1}", "column", on=board)


def stack(scene: Scene, variant: int) -> None:
    """Layers centred on each other, widest at the bottom (a burger, a cake, a pyramid)."""
    burger = _target_has(scene, "burger", "sandwich")
    cake = _target_has(scene, "cake", "cupcake")

    def layerable(t: BlockType) -> bool:
        return (is_flat(t) or is_compact(t)) and not is_beam(t) and width(t) >= 30

    instances = [
        t for t in scene.pool.remaining() if layerable(t) for _ in range(scene.pool.left(t))
    ]
    if cake:
        instances = [t for t in instances if t.shape is Shape.CYLINDER] or instances
    if not instances:
        raise Unbuildable("nothing to layer")
    instances.sort(key=lambda t: (-width(t), -top_area(t)))
    bottom, rest = instances[0], instances[1:]
    top: list[BlockType] = []
    if burger:
        # the narrowest, tallest pieces make the top bun; the middle alternates fillings
        domes = [t for t in rest if not is_flat(t) or t.extents_mm[2] >= 0.4 * width(t)]
        top = sorted(domes, key=lambda t: -width(t))
        rest = [t for t in rest if t not in top] if top else rest
        by_type: dict[str, list[BlockType]] = {}
        for t in rest:
            by_type.setdefault(t.key, []).append(t)
        rest = []
        while any(by_type.values()):
            for key in list(by_type):
                if by_type[key]:
                    rest.append(by_type[key].pop())
    order = [bottom, *rest, *top]
    placed: list[Placed] = []
    for k, t in enumerate(order):
        part = long_x(t)
        yaw = 0.0
        name, color = f"layer {k + 1}", None
        if burger:
            if k == 0:
                name, color = BURGER_LAYERS[0]
            elif t in top and k >= len(order) - len(top):
                name, color = (
                    ("top bun", BUN_TOP) if k == len(order) - len(top) else ("sesame top", BUN_TOP)
                )
            else:
                name, color = BURGER_LAYERS[1 + (k - 1) % (len(BURGER_LAYERS) - 1)]
            if t.shape is Shape.CUBOID and abs(part.dx - part.dy) < 1e-6:
                yaw = 45.0  # a cheese slice, corners out
        elif cake:
            name = (
                ["bottom tier", "middle tier", "top tier"][min(k, 2)] if k < 3 else f"tier {k + 1}"
            )
        if scene.try_put(part, 0.0, 0.0, name, "layer", yaw=yaw, color=color) is None:
            continue
        placed.append(scene.placed[-1])
    if not placed:
        raise Unbuildable("no layer could be placed")
    if cake or variant > 0:
        candles = [t for t in scene.pool.remaining() if is_upright(t) or is_cube(t)]
        candles.sort(key=lambda t: (not is_upright(t), width(t)))
        ring_on(scene, placed[-1], candles, name="candle", role="detail", count=4)


def boat(scene: Scene, variant: int) -> None:
    """A hull, a superstructure at the back, a bridge, a funnel, masts at the front."""
    hull_type = pick_deck(scene, cuboid_only=True) or pick_deck(scene)
    if hull_type is None:
        raise Unbuildable("no hull")
    hull = scene.put(long_x(hull_type), 0.0, 0.0, "hull", "hull")
    hx, hy = hull.part.dx, hull.part.dy
    upper = pick_deck(scene)
    upper_placed = None
    back = -hx / 2.0
    if upper is not None and width(upper) <= hx * 0.85:
        part = long_x(upper)
        if part.dy <= hy:
            x = -(hx - part.dx) / 2.0 + 2.0
            upper_placed = scene.try_put(part, x, 0.0, "superstructure", "cabin", on=hull)
    level = upper_placed or hull
    bridge_type = pick_cube(scene, largest=True, max_width=min(level.part.dx, level.part.dy))
    bridge_placed = None
    if bridge_type is not None:
        bx = level.x if upper_placed else back / 2.0
        bridge_placed = scene.try_put(native(bridge_type), bx, 0.0, "bridge", "cabin")
    funnel = pick_post(scene, max_width=30)
    if funnel is not None:
        holder = bridge_placed or level
        scene.try_put(native(funnel), holder.x, holder.y, "funnel", "funnel")
    # masts on the fore deck, on the hull itself
    fore_start = (upper_placed.x + upper_placed.part.dx / 2.0) if upper_placed else 0.0
    fore_x = (fore_start + hx / 2.0) / 2.0
    pair = pick_post(scene, max_width=30, n=2)
    if pair is not None and 2 * width(pair) + GAP_MM + 2.0 <= hy:
        offset = width(pair) / 2.0 + GAP_MM / 2.0 + 1.0
        mast_spots = [(fore_x, -offset), (fore_x, offset)]
    else:
        mast_spots = [(fore_x, 0.0)]
    for k, (x, y) in enumerate(mast_spots):
        mast = pick_post(scene, max_width=30)
        if mast is None:
            break
        scene.try_put(native(mast), x, y, ["foremast", "mainmast"][k], "mast", on=hull)
    cargo = pick_cube(scene, max_width=30)
    if cargo is not None:
        scene.try_put(native(cargo), back + 14.0, 0.0, "lifeboat", "detail", on=hull)
    del back


def vehicle(scene: Scene, variant: int) -> None:
    """A chassis on four wheels, a cabin at the back, lights at the front."""
    chassis_type = pick_deck(scene, cuboid_only=True) or pick_deck(scene)
    if chassis_type is None:
        raise Unbuildable("no chassis")
    chassis = long_x(chassis_type)
    names = ["rear left wheel", "front left wheel", "rear right wheel", "front right wheel"]
    try:
        body = deck_on_legs(
            scene,
            chassis,
            deck_name="chassis",
            deck_role="chassis",
            leg_role="wheel",
            leg_names=names,
            counts=(4,),
            prefer_short=True,
        )
    except Unbuildable:
        body = scene.put(chassis, 0.0, 0.0, "chassis", "chassis")
    cabin = pick_cube(scene, largest=True, max_width=min(chassis.dx, chassis.dy))
    if cabin is not None:
        part = native(cabin)
        scene.try_put(part, -(chassis.dx - part.dx) / 2.0 + 2.0, body.y, "cabin", "cabin", on=body)
    hood = pick_cube(scene, max_width=min(chassis.dx, chassis.dy) * 0.5)
    if hood is not None:
        part = native(hood)
        scene.try_put(
            part, chassis.dx / 2.0 - part.dx / 2.0 - 2.0, 0.0, "engine", "detail", on=body
        )


def humanoid(scene: Scene, variant: int) -> None:
    """Two legs, hips, a torso, shoulders with hands, a head."""
    hips_type = pick_deck(scene) or pick_beam(scene)
    if hips_type is None:
        raise Unbuildable("no hips")
    hips = long_x(hips_type)

    def sturdy(t: BlockType) -> bool:
        # legs at least half as deep as the hips, so the hips do not rock on them
        return thinness(t) >= 0.5 * hips.dy and t.extents_mm[2] >= 25 and width(t) <= 0.6 * hips.dx

    leg_type = None
    if variant == 0:
        leg_type = scene.pool.pick(
            lambda t: sturdy(t) and not is_flat(t) and not is_beam(t),
            key=lambda t: (t.extents_mm[2], -top_area(t)),
            n=2,
        )
    leg_type = leg_type or pick_post(scene, n=2) or pick_legs(scene, 2)
    if leg_type is None:
        raise Unbuildable("no legs")
    leg = native(leg_type)
    ox = max(leg.dx / 2.0 + GAP_MM / 2.0 + 2.5, min(hips.dx / 2.0 - leg.dx / 2.0, 30.0))
    scene.put(leg, -ox, 0.0, "left leg", "leg")
    scene.put(leg, ox, 0.0, "right leg", "leg")
    board = scene.put(hips, 0.0, 0.0, "hips", "torso")
    # a torso of two posts side by side carries the shoulders steadily; else one block
    twin = pick_post(scene, max_width=(hips.dx - GAP_MM) / 2.0, n=2)
    torso: list[Placed] = []
    if twin is not None:
        part = native(twin)
        tx = part.dx / 2.0 + GAP_MM / 2.0 + 0.5
        for name, x in (("left torso", -tx), ("right torso", tx)):
            got = scene.try_put(part, x, 0.0, name, "torso", on=board)
            if got is not None:
                torso.append(got)
        if len(torso) == 1:
            scene.remove_last()
            torso = []
    if not torso:
        single = pick_cube(scene, largest=True, max_width=min(hips.dx, hips.dy))
        if single is None:
            raise Unbuildable("no torso")
        torso = [scene.put(native(single), 0.0, 0.0, "torso", "torso", on=board)]
    holder = torso[0]
    shoulders = pick_beam(scene)
    if shoulders is not None:
        got = scene.try_put(long_x(shoulders), 0.0, 0.0, "shoulders and arms", "arm")
        if got is not None:
            holder = got
    head_type = pick_cube(scene, max_width=40.0) or pick_cube(scene)
    head = None
    if head_type is not None and (holder.part.dx >= width(head_type) or len(torso) == 1):
        head = scene.try_put(native(head_type), 0.0, 0.0, "head", "head", on=holder)
    if holder.name.startswith("shoulders"):
        for k, side in enumerate((-1.0, 1.0)):
            hand = pick_cube(scene, max_width=30)
            if hand is None:
                break
            x = side * (holder.part.dx / 2.0 - width(hand) / 2.0)
            scene.try_put(native(hand), x, 0.0, ["left hand", "right hand"][k], "arm", on=holder)
    if head is not None and head.top <= 170:
        antenna = scene.pool.pick(
            lambda t: is_cube(t) and width(t) <= head.part.dx, key=lambda t: -top_area(t)
        )
        if antenna is not None:
            scene.try_put(native(antenna), 0.0, 0.0, "antenna", "detail", on=head)


def domed(scene: Scene, variant: int) -> None:
    """A platform, corner minarets, a central hall, a roof and a dome of discs."""
    platform_type = pick_deck(scene)
    if platform_type is None:
        raise Unbuildable("no platform")
    platform = scene.put(long_x(platform_type), 0.0, 0.0, "platform", "base")
    px, py = platform.part.dx, platform.part.dy
    minaret = pick_post(scene, max_width=30, n=4) or pick_post(scene, max_width=30, n=2)
    if minaret is not None:
        part = native(minaret)
        n = min(4, scene.pool.left(minaret))
        ox, oy = px / 2.0 - part.dx / 2.0 - 1.0, py / 2.0 - part.dy / 2.0 - 1.0
        spots = [(-ox, -oy), (ox, -oy), (-ox, oy), (ox, oy)] if n >= 4 else [(-ox, 0.0), (ox, 0.0)]
        for k, (x, y) in enumerate(spots):
            scene.try_put(part, x, y, f"minaret {k + 1}", "minaret", on=platform)
    hall_type = pick_cube(scene, largest=True, max_width=min(px, py) * 0.7)
    holder: Placed = platform
    if hall_type is not None:
        got = scene.try_put(native(hall_type), 0.0, 0.0, "main hall", "wall")
        holder = got or platform
    roof_type = pick_deck(scene)
    if roof_type is not None and holder is not platform:
        got = scene.try_put(long_x(roof_type), 0.0, 0.0, "roof", "roof")
        holder = got or holder
    dome = column(
        scene,
        0.0,
        0.0,
        names=["drum", "dome", "upper dome", "finial"],
        role="dome",
        accept=lambda t: t.shape is Shape.CYLINDER or is_cube(t),
        max_blocks=3,
    )
    if not dome and holder is platform and minaret is None:
        raise Unbuildable("nothing but a platform")


def seat(scene: Scene, variant: int) -> None:
    """A seat on feet, a backrest behind it, armrests and cushions."""
    seat_type = scene.pool.pick(
        lambda t: (is_flat(t) or is_beam(t)) and not is_panel(t), key=lambda t: width(t)
    )
    if seat_type is None:
        raise Unbuildable("no seat")
    seat_part = long_x(seat_type)
    foot = scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and thinness(t) <= seat_part.dy + 1,
        key=lambda t: (max(t.extents_mm[:2]) <= seat_part.dy + 1, top_area(t)),
        n=2,
    )
    # a thick seat sits on the table (a low stack builds more reliably); a thin one on feet
    on_feet = foot is not None and (variant == 1 or seat_part.dz < THICK_SEAT_MM)
    if on_feet:
        part = long_y(foot)
        if part.dy > seat_part.dy + 0.5:
            part = long_x(foot)
        x = seat_part.dx / 2.0 - part.dx / 2.0
        scene.put(part, -x, 0.0, "left foot", "leg")
        scene.put(part, x, 0.0, "right foot", "leg")
    board = scene.put(seat_part, 0.0, 0.0, "seat", "seat")
    back_type = scene.pool.pick(lambda t: is_panel(t), key=lambda t: width(t))
    if back_type is not None:
        part = long_x(back_type)
        y = seat_part.dy / 2.0 + GAP_MM + part.dy / 2.0
        scene.try_put(part, 0.0, y, "backrest", "backrest", on=GROUND)
    else:
        back = pick_beam(scene, max_length=seat_part.dx + 10)
        if back is not None:
            part = long_x(back)
            scene.try_put(
                part, 0.0, seat_part.dy / 2.0 - part.dy / 2.0, "backrest", "backrest", on=board
            )
    for k, side in enumerate((-1.0, 1.0)):
        arm = foot if foot is not None and scene.pool.left(foot) > 0 else None
        arm = arm or pick_cube(scene, max_width=seat_part.dy)
        if arm is None:
            break
        part = long_y(arm) if long_y(arm).dy <= seat_part.dy + 0.5 else native(arm)
        x = side * (seat_part.dx / 2.0 - part.dx / 2.0)
        scene.try_put(part, x, board.y, ["left armrest", "right armrest"][k], "cushion", on=board)
    arms = [p for p in scene.placed if p.name.endswith("armrest")]
    inner = seat_part.dx - 2 * (max((p.part.dx for p in arms), default=0.0) + GAP_MM)
    pillow = pick_cube(scene, max_width=seat_part.dy)
    if pillow is not None:
        n = min(3, int((inner + GAP_MM) // (width(pillow) + GAP_MM + 1.0)))
        for k, x in enumerate(spread(n, inner - width(pillow) - 2.0)):
            t = pick_cube(scene, max_width=seat_part.dy)
            if t is None:
                break
            scene.try_put(native(t), x, 0.0, f"cushion {k + 1}", "cushion", on=board)


def fan(scene: Scene, variant: int) -> None:
    """A mount, a motor hub, crossed blades, a cap."""
    blades = [t for t in scene.pool.remaining() if is_beam(t) and not is_panel(t)]
    blade_type = max(blades, key=lambda t: (scene.pool.left(t), width(t)), default=None)
    if blade_type is None:
        blade_type = pick_deck(scene)
    if blade_type is None:
        raise Unbuildable("no blades")
    mount = pick_post(scene, max_width=30)
    if mount is not None and variant == 0:
        scene.put(native(mount), 0.0, 0.0, "mount rod", "hub")
    hub = pick_cube(scene, max_width=40)
    if hub is not None:
        scene.try_put(native(hub), 0.0, 0.0, "motor", "hub")
    n = min(3, scene.pool.left(blade_type))
    for k in range(n):
        yaw = 180.0 * k / n
        if (
            scene.try_put(long_x(blade_type), 0.0, 0.0, f"blade pair {k + 1}", "blade", yaw=yaw)
            is None
        ):
            break
    cap = pick_cube(scene, max_width=40)
    if cap is not None:
        scene.try_put(native(cap), 0.0, 0.0, "light", "hub")
    if not scene.placed:
        raise Unbuildable("no fan")


def garden(scene: Scene, variant: int) -> None:
    """A ground slab with trees: a trunk, a canopy and fruit on each."""
    flats = sorted((t for t in scene.pool.remaining() if is_flat(t)), key=lambda t: -top_area(t))
    ground: Placed | None = None
    dominant = flats and (len(flats) == 1 or top_area(flats[0]) >= 2.0 * top_area(flats[1]))
    if dominant and top_area(flats[0]) >= 8000 and variant == 0:
        ground = scene.put(long_x(flats[0]), 0.0, 0.0, "ground", "ground")
    span_x = ground.part.dx if ground else 2 * BUILD_AREA_HALF_MM - 20
    trunks = [
        t
        for t in scene.pool.remaining()
        if (is_upright(t) or (t.shape is Shape.CYLINDER and not is_flat(t))) and not is_beam(t)
    ]
    trunks.sort(key=lambda t: (t.shape is not Shape.CYLINDER, -top_area(t)))
    canopies = [t for t in scene.pool.remaining() if is_flat(t)]
    canopies.sort(key=lambda t: -top_area(t))
    n_trees = min(3, sum(scene.pool.left(t) for t in trunks)) if trunks else 0
    if n_trees == 0:
        raise Unbuildable("no trunks")
    placed_trees = 0
    xs = spread(n_trees, span_x * 0.5) if n_trees > 1 else [0.0]
    for k, x in enumerate(xs):
        trunk = next((t for t in trunks if scene.pool.left(t) > 0), None)
        if trunk is None:
            break
        got = scene.try_put(native(trunk), x, 0.0, f"tree trunk {k + 1}", "trunk")
        if got is None:
            continue
        placed_trees += 1
        canopy = next(
            (t for t in canopies if scene.pool.left(t) > 0 and width(t) >= width(trunk)), None
        )
        crown = (
            scene.try_put(long_x(canopy), x, 0.0, f"canopy {k + 1}", "canopy") if canopy else None
        )
        fruit = pick_cube(scene, max_width=30)
        if fruit is not None and crown is not None:
            scene.try_put(native(fruit), x, 0.0, f"fruit {k + 1}", "fruit")
    if placed_trees == 0:
        raise Unbuildable("no tree fits")
    for k in range(2):
        bush = pick_cube(scene, max_width=40)
        if bush is None:
            break
        y = (ground.part.dy / 2.0 - width(bush) / 2.0 - 3.0) if ground else 60.0
        scene.try_put(native(bush), 0.0, -y, f"bush {k + 1}", "canopy", on=ground or GROUND)


def piano(scene: Scene, variant: int) -> None:
    """A body on short legs, a keyboard at the front, a lid behind, a bench in front."""
    body_type = pick_deck(scene, cuboid_only=True) or pick_deck(scene)
    if body_type is None:
        raise Unbuildable("no body")
    body = long_x(body_type)
    board = None
    if variant == 1:
        # short legs under the heavy keys and lid twist in the robot's builds: on the table
        # first (variant 0), on legs only as the second choice
        with contextlib.suppress(Unbuildable):
            board = deck_on_legs(
                scene, body, deck_name="body", deck_role="body", counts=(4, 3), prefer_short=True
            )
    if board is None:
        board = scene.put(body, 0.0, 0.0, "body", "body")
    keys = pick_beam(scene, max_length=body.dx + 10)
    if keys is not None:
        part = long_x(keys)
        scene.try_put(part, 0.0, -(body.dy / 2.0 - part.dy / 2.0), "keyboard", "keys", on=board)
    lid = pick_beam(scene, max_length=body.dx + 10) or pick_cube(scene, largest=True)
    lid_placed = None
    if lid is not None:
        part = long_x(lid)
        lid_placed = scene.try_put(
            part, 0.0, body.dy / 2.0 - part.dy / 2.0, "lid", "detail", on=board
        )
    stand = scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and not is_cube(t), key=lambda t: -top_area(t)
    ) or pick_cube(scene, max_width=30)
    if stand is not None and lid_placed is not None:
        scene.try_put(long_x(stand), 0.0, lid_placed.y, "music stand", "detail")
    if lid_placed is not None:
        # candlesticks on the lid, either side of the music stand
        stand_half = max(
            (p.part.dx / 2.0 for p in scene.placed if p.name == "music stand"), default=0.0
        )
        for k, side in enumerate((-1.0, 1.0)):
            candle = pick_cube(scene, max_width=lid_placed.part.dy + 1)
            if candle is None:
                break
            x = side * (stand_half + GAP_MM + width(candle) / 2.0 + 1.0)
            scene.try_put(
                native(candle), x, lid_placed.y, f"candlestick {k + 1}", "detail", on=lid_placed
            )
    bench_y = board.y - body.dy / 2.0 - GAP_MM - 15.0
    for k, x in enumerate((0.0,) if pick_cube(scene, max_width=40, n=2) is None else (-16.0, 16.0)):
        bench = pick_cube(scene, max_width=40)
        if bench is None:
            break
        part = long_x(bench)
        scene.try_put(part, x, bench_y - part.dy / 2.0, f"bench {k + 1}", "seat", on=GROUND)


def fish(scene: Scene, variant: int) -> None:
    """A long body on two stands, a head at the front, a dorsal fin, a raised tail."""
    body_type = pick_beam(scene) or pick_deck(scene, cuboid_only=True)
    if body_type is None:
        raise Unbuildable("no body")
    body = long_x(body_type)
    stand = pick_legs(scene, 2, None)
    half = body.dx / 2.0
    if stand is not None and variant == 0:
        part = native(stand)
        ox = max(half * 0.6, part.dx / 2.0 + GAP_MM)
        if ox + part.dx / 2.0 > half:
            ox = half - part.dx / 2.0
        names = ["rear stand", "front stand"]
        scene.put(part, -ox, 0.0, names[0], "leg")
        scene.put(part, ox, 0.0, names[1], "leg")
    body_placed = scene.put(body, 0.0, 0.0, "body", "body")
    fin = pick_post(scene, max_width=body.dy + 1) or pick_cube(scene, max_width=body.dy + 1)
    if fin is not None:
        scene.try_put(native(fin), 0.0, 0.0, "dorsal fin", "fin", on=body_placed)
    head = pick_cube(scene, max_width=body.dy + 1)
    if head is not None:
        scene.try_put(native(head), half - width(head) / 2.0, 0.0, "head", "head", on=body_placed)
    for name in ("tail", "tail fin"):
        tail = pick_cube(scene, max_width=body.dy + 1)
        if tail is None:
            break
        scene.try_put(native(tail), -half + width(tail) / 2.0, 0.0, name, "tail")


def monument(scene: Scene, variant: int) -> None:
    """The fallback: a plinth, a central column, symmetric pairs around it."""
    plinth_type = pick_deck(scene)
    plinth: Placed | None = None
    if plinth_type is not None:
        plinth = scene.put(long_x(plinth_type), 0.0, 0.0, "plinth", "base")
    # symmetric pairs first, at the plinth's ends, so the column goes up between them
    pairs = [
        t
        for t in scene.pool.remaining()
        if scene.pool.left(t) >= 2 and (is_upright(t) or is_compact(t)) and not is_flat(t)
    ]
    pairs.sort(key=lambda t: (-is_upright(t), -top_area(t)))
    if plinth is not None and pairs:
        t = pairs[0]
        part = native(t)
        x = plinth.part.dx / 2.0 - part.dx / 2.0 - 1.0
        for k, side in enumerate((-1.0, 1.0)):
            scene.try_put(
                part, side * x, 0.0, ["left pillar", "right pillar"][k], "column", on=plinth
            )
    column(
        scene,
        0.0,
        0.0,
        names=["pedestal", "statue", "crown", "finial", "tip"],
        role="column",
        roles=["column", "column", "spire", "top"],
        max_blocks=4,
    )
    if not scene.placed:
        raise Unbuildable("nothing placed")


def ground_grid(scene: Scene, variant: int) -> None:
    """Every block that stands well, on the table in rows (the simplest valid design)."""
    for t in sorted(scene.pool.remaining(), key=lambda t: -top_area(t)):
        part = native(t) if (is_compact(t) or is_upright(t) or is_flat(t)) else laid_long_x(t)
        while scene.pool.left(t) > 0:
            if (
                on_ground_free(
                    scene,
                    part,
                    f"block {len(scene.placed) + 1}",
                    "detail",
                    prefer=(-BUILD_AREA_HALF_MM, -BUILD_AREA_HALF_MM),
                )
                is None
            ):
                break


def single_block(scene: Scene, variant: int) -> None:
    """The last resort: the steadiest block, alone in the middle."""
    t = scene.pool.pick(lambda t: True, key=lambda t: (is_compact(t), top_area(t)))
    if t is None:
        raise Unbuildable("the block set is empty")
    part = native(t) if is_compact(t) or is_flat(t) else laid_long_x(t)
    scene.put(part, 0.0, 0.0, "block", "detail")


ARCHETYPES: dict[str, tuple[Builder, int]] = {
    # name: (builder, number of variants)
    "quadruped": (quadruped, 3),
    "tower": (tower, 2),
    "table": (table, 2),
    "house": (house, 2),
    "bridge": (bridge, 2),
    "stack": (stack, 2),
    "boat": (boat, 1),
    "vehicle": (vehicle, 1),
    "humanoid": (humanoid, 2),
    "domed": (domed, 1),
    "seat": (seat, 2),
    "fan": (fan, 2),
    "garden": (garden, 2),
    "piano": (piano, 2),
    "fish": (fish, 2),
    "monument": (monument, 1),
}

# simpler compositions to fall back on, in order, when an archetype cannot be built
FALLBACKS: list[tuple[str, Builder]] = [
    ("monument", monument),
    ("tower", tower),
    ("stack", stack),
    ("ground grid", ground_grid),
    ("single block", single_block),
]
