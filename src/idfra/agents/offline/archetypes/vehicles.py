"""Vehicles: a boat and a wheeled vehicle."""

from __future__ import annotations

from dataclasses import dataclass

from idfra.agents.offline.archetypes.archetype import Archetype
from idfra.agents.offline.compose import deck_on_legs
from idfra.agents.offline.orientations import long_x, native
from idfra.agents.offline.roles import pick_cube, pick_deck, pick_post, width
from idfra.agents.offline.scene import GAP_MM, Scene, Unbuildable


@dataclass(frozen=True)
class BoatProportions:
    # the superstructure is at most this share of the hull's length, this far from its stern
    superstructure_length_ratio: float = 0.85
    superstructure_inset_mm: float = 2.0
    # funnels, masts and the lifeboat are this wide at most
    small_part_max_width_mm: float = 30.0
    # two masts side by side need this much beyond the gap; each stands this far off the gap
    mast_pair_margin_mm: float = 2.0
    mast_offset_mm: float = 1.0
    # the lifeboat sits this far in from the stern
    lifeboat_inset_mm: float = 14.0


@dataclass(frozen=True)
class VehicleProportions:
    # the cabin and the engine stand this far in from the chassis's ends
    end_inset_mm: float = 2.0
    # the engine is at most this share of the chassis's narrow side
    engine_width_ratio: float = 0.5


BOAT_PROPORTIONS = BoatProportions()
VEHICLE_PROPORTIONS = VehicleProportions()


def boat(scene: Scene, variant: int) -> None:
    """A hull, a superstructure at the back, a bridge, a funnel, masts at the front."""
    p = BOAT_PROPORTIONS
    hull_type = pick_deck(scene, cuboid_only=True) or pick_deck(scene)
    if hull_type is None:
        raise Unbuildable("no hull")
    hull = scene.put(long_x(hull_type), 0.0, 0.0, "hull", "hull")
    hx, hy = hull.part.dx, hull.part.dy
    upper = pick_deck(scene)
    upper_placed = None
    back = -hx / 2.0
    if upper is not None and width(upper) <= hx * p.superstructure_length_ratio:
        part = long_x(upper)
        if part.dy <= hy:
            x = -(hx - part.dx) / 2.0 + p.superstructure_inset_mm
            upper_placed = scene.try_put(part, x, 0.0, "superstructure", "cabin", on=hull)
    level = upper_placed or hull
    bridge_type = pick_cube(scene, largest=True, max_width=min(level.part.dx, level.part.dy))
    bridge_placed = None
    if bridge_type is not None:
        bx = level.x if upper_placed else back / 2.0
        bridge_placed = scene.try_put(native(bridge_type), bx, 0.0, "bridge", "cabin")
    funnel = pick_post(scene, max_width=p.small_part_max_width_mm)
    if funnel is not None:
        holder = bridge_placed or level
        scene.try_put(native(funnel), holder.x, holder.y, "funnel", "funnel")
    # masts on the fore deck, on the hull itself
    fore_start = (upper_placed.x + upper_placed.part.dx / 2.0) if upper_placed else 0.0
    fore_x = (fore_start + hx / 2.0) / 2.0
    pair = pick_post(scene, max_width=p.small_part_max_width_mm, n=2)
    if pair is not None and 2 * width(pair) + GAP_MM + p.mast_pair_margin_mm <= hy:
        offset = width(pair) / 2.0 + GAP_MM / 2.0 + p.mast_offset_mm
        mast_spots = [(fore_x, -offset), (fore_x, offset)]
    else:
        mast_spots = [(fore_x, 0.0)]
    for k, (x, y) in enumerate(mast_spots):
        mast = pick_post(scene, max_width=p.small_part_max_width_mm)
        if mast is None:
            break
        scene.try_put(native(mast), x, y, ["foremast", "mainmast"][k], "mast", on=hull)
    cargo = pick_cube(scene, max_width=p.small_part_max_width_mm)
    if cargo is not None:
        scene.try_put(native(cargo), back + p.lifeboat_inset_mm, 0.0, "lifeboat", "detail", on=hull)
    del back


def vehicle(scene: Scene, variant: int) -> None:
    """A chassis on four wheels, a cabin at the back, lights at the front."""
    p = VEHICLE_PROPORTIONS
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
        x = -(chassis.dx - part.dx) / 2.0 + p.end_inset_mm
        scene.try_put(part, x, body.y, "cabin", "cabin", on=body)
    hood = pick_cube(scene, max_width=min(chassis.dx, chassis.dy) * p.engine_width_ratio)
    if hood is not None:
        part = native(hood)
        scene.try_put(
            part,
            chassis.dx / 2.0 - part.dx / 2.0 - p.end_inset_mm,
            0.0,
            "engine",
            "detail",
            on=body,
        )


BOAT = Archetype("boat", boat, 1, BOAT_PROPORTIONS)
VEHICLE = Archetype("vehicle", vehicle, 1, VEHICLE_PROPORTIONS)
