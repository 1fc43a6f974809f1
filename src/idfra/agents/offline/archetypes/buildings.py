"""Buildings: a tower, a house, a bridge, a domed hall, and the monument fallback."""

from __future__ import annotations

import math
from dataclasses import dataclass

from idfra.agents.offline.archetypes.archetype import Archetype
from idfra.agents.offline.compose import column, deck_on_legs, leg_offsets
from idfra.agents.offline.orientations import long_x, long_y, native
from idfra.agents.offline.roles import (
    is_compact,
    is_cube,
    is_flat,
    is_upright,
    pick_beam,
    pick_cube,
    pick_deck,
    pick_post,
    top_area,
    width,
)
from idfra.agents.offline.scene import GAP_MM, Placed, Scene, Unbuildable
from idfra.blocks import Shape
from idfra.geometry import GROUND


@dataclass(frozen=True)
class TowerProportions:
    # the second platform is at most this share of the first's top area
    second_platform_area_ratio: float = 1.05
    # flat blocks no wider than this may still go into the spire
    spire_flat_max_width_mm: float = 60.0


@dataclass(frozen=True)
class HouseProportions:
    # corner walls are at most this share of the roof's narrow side, and at least this tall
    wall_width_ratio: float = 0.45
    min_wall_height_mm: float = 35.0
    # a door this narrow at most, and this much lower than the walls at least
    door_max_width_mm: float = 35.0
    door_headroom_mm: float = 5.0
    # the ridge may overhang the roof by this much in all
    ridge_overhang_mm: float = 15.0
    # chimneys, path stones: this wide at most
    small_part_max_width_mm: float = 30.0
    # the chimney stands this far in from the roof's end, this far clear of the ridge
    chimney_inset_mm: float = 6.0
    chimney_ridge_clearance_mm: float = 1.0
    # where the chimney goes if not beside the ridge: this share of the roof's depth off-centre
    chimney_offset_ratio: float = 0.25
    # a path of this many stones, this much further apart than the gap
    path_stones: int = 2
    path_spacing_mm: float = 3.0


@dataclass(frozen=True)
class BridgeProportions:
    # the railing may overhang the deck by this much in all
    rail_overhang_mm: float = 20.0
    # lamp posts: this wide at most, this far in from the deck's ends and sides
    lamp_max_width_mm: float = 30.0
    lamp_inset_mm: float = 2.0


@dataclass(frozen=True)
class DomedProportions:
    # minarets: this wide at most, this far in from the platform's corners
    minaret_max_width_mm: float = 30.0
    minaret_inset_mm: float = 1.0
    # the main hall is at most this share of the platform's narrow side
    hall_width_ratio: float = 0.7
    # the dome: at most this many blocks
    dome_blocks: int = 3


@dataclass(frozen=True)
class MonumentProportions:
    # the pillars stand this far in from the plinth's ends
    pillar_inset_mm: float = 1.0
    # the central column: at most this many blocks
    column_blocks: int = 4


TOWER_PROPORTIONS = TowerProportions()
HOUSE_PROPORTIONS = HouseProportions()
BRIDGE_PROPORTIONS = BridgeProportions()
DOMED_PROPORTIONS = DomedProportions()
MONUMENT_PROPORTIONS = MonumentProportions()


def tower(scene: Scene, variant: int) -> None:
    """A platform on four legs (or a plinth), a second crossing platform, a tapering spire."""
    p = TOWER_PROPORTIONS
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
        if (
            second is not None
            and top_area(second) <= top_area(deck_type) * p.second_platform_area_ratio
        ):
            part = long_y(second) if second.key == deck_type.key else long_x(second)
            scene.try_put(part, 0.0, 0.0, "second platform", "platform")
    spire = column(
        scene,
        0.0,
        0.0,
        names=["shaft", "upper shaft", "lantern", "spire", "tip"],
        role="column",
        roles=["column", "column", "spire", "spire", "top"],
        accept=lambda t: not is_flat(t) or width(t) <= p.spire_flat_max_width_mm,
    )
    if not spire and base is None:
        raise Unbuildable("nothing to build a tower from")


def house(scene: Scene, variant: int) -> None:
    """Four corner walls, a door, a roof with a ridge and a chimney."""
    p = HOUSE_PROPORTIONS
    roof_type = pick_deck(scene)
    if roof_type is None:
        raise Unbuildable("no roof")
    roof = long_x(roof_type)
    leg_names = ["back left wall", "front left wall", "back right wall", "front right wall"]
    if variant == 0:
        wall = pick_post(scene, max_width=min(roof.dx, roof.dy) * p.wall_width_ratio, n=4)
        if wall is not None and wall.extents_mm[2] >= p.min_wall_height_mm:
            offsets = leg_offsets(roof, native(wall), 4)
            for (x, y), name in zip(offsets, leg_names, strict=True):
                scene.put(native(wall), x, y, name, "wall")
            door = pick_cube(scene, max_width=p.door_max_width_mm)
            if door is not None and door.extents_mm[2] < wall.extents_mm[2] - p.door_headroom_mm:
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
    ridge = pick_beam(scene, max_length=roof.dx + p.ridge_overhang_mm)
    ridge_half = 0.0
    if ridge is not None and scene.try_put(long_x(ridge), 0.0, 0.0, "ridge", "roof"):
        ridge_half = long_x(ridge).dy / 2.0
    chimney = pick_cube(scene, max_width=p.small_part_max_width_mm) or pick_post(
        scene, max_width=p.small_part_max_width_mm
    )
    if chimney is not None:
        part = native(chimney)
        x = roof.dx / 2.0 - part.dx / 2.0 - p.chimney_inset_mm
        for y in (
            ridge_half + GAP_MM + part.dy / 2.0 + p.chimney_ridge_clearance_mm,
            roof.dy * p.chimney_offset_ratio,
            0.0,
        ):
            if scene.try_put(part, x, y, "chimney", "chimney"):
                break
    # a path of stepping stones to the door
    for k in range(p.path_stones):
        stone = pick_cube(scene, max_width=p.small_part_max_width_mm)
        if stone is None:
            break
        y = -(
            roof.dy / 2.0
            + GAP_MM
            + width(stone) / 2.0
            + k * (width(stone) + GAP_MM + p.path_spacing_mm)
        )
        scene.try_put(native(stone), 0.0, y, f"path stone {k + 1}", "detail", on=GROUND)


def bridge(scene: Scene, variant: int) -> None:
    """Piers, a deck across them, a railing and lamp posts."""
    p = BRIDGE_PROPORTIONS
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
    rail = pick_beam(scene, max_length=deck.dx + p.rail_overhang_mm)
    if rail is not None:
        part = long_x(rail)
        y = -(deck.dy / 2.0 - part.dy / 2.0)
        if deck.dy >= 2 * part.dy + GAP_MM:
            scene.try_put(part, 0.0, board.y + y, "railing", "rail", on=board)
    for k, x in enumerate((-deck.dx / 2.0, deck.dx / 2.0)):
        lamp = pick_post(scene, max_width=p.lamp_max_width_mm) or pick_cube(
            scene, max_width=p.lamp_max_width_mm
        )
        if lamp is None:
            break
        part = native(lamp)
        lx = x - math.copysign(part.dx / 2.0 + p.lamp_inset_mm, x)
        ly = deck.dy / 2.0 - part.dy / 2.0 - p.lamp_inset_mm
        if scene.try_put(part, lx, ly, f"lamp post {k + 1}", "column", on=board) is None:
            scene.try_put(part, lx, 0.0, f"lamp post {k + 1}", "column", on=board)


def domed(scene: Scene, variant: int) -> None:
    """A platform, corner minarets, a central hall, a roof and a dome of discs."""
    p = DOMED_PROPORTIONS
    platform_type = pick_deck(scene)
    if platform_type is None:
        raise Unbuildable("no platform")
    platform = scene.put(long_x(platform_type), 0.0, 0.0, "platform", "base")
    px, py = platform.part.dx, platform.part.dy
    minaret = pick_post(scene, max_width=p.minaret_max_width_mm, n=4) or pick_post(
        scene, max_width=p.minaret_max_width_mm, n=2
    )
    if minaret is not None:
        part = native(minaret)
        n = min(4, scene.pool.left(minaret))
        ox, oy = (
            px / 2.0 - part.dx / 2.0 - p.minaret_inset_mm,
            py / 2.0 - part.dy / 2.0 - p.minaret_inset_mm,
        )
        spots = [(-ox, -oy), (ox, -oy), (-ox, oy), (ox, oy)] if n >= 4 else [(-ox, 0.0), (ox, 0.0)]
        for k, (x, y) in enumerate(spots):
            scene.try_put(part, x, y, f"minaret {k + 1}", "minaret", on=platform)
    hall_type = pick_cube(scene, largest=True, max_width=min(px, py) * p.hall_width_ratio)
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
        max_blocks=p.dome_blocks,
    )
    if not dome and holder is platform and minaret is None:
        raise Unbuildable("nothing but a platform")


def monument(scene: Scene, variant: int) -> None:
    """The fallback: a plinth, a central column, symmetric pairs around it."""
    p = MONUMENT_PROPORTIONS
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
        x = plinth.part.dx / 2.0 - part.dx / 2.0 - p.pillar_inset_mm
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
        max_blocks=p.column_blocks,
    )
    if not scene.placed:
        raise Unbuildable("nothing placed")


TOWER = Archetype("tower", tower, 2, TOWER_PROPORTIONS)
HOUSE = Archetype("house", house, 2, HOUSE_PROPORTIONS)
BRIDGE = Archetype("bridge", bridge, 2, BRIDGE_PROPORTIONS)
DOMED = Archetype("domed", domed, 1, DOMED_PROPORTIONS)
MONUMENT = Archetype("monument", monument, 1, MONUMENT_PROPORTIONS)
