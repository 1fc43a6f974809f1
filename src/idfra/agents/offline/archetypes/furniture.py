"""Furniture: a table (with seats for a set), a seat, a piano."""

from __future__ import annotations

import contextlib
import math
from dataclasses import dataclass

from idfra.agents.offline.archetypes.archetype import Archetype
from idfra.agents.offline.compose import deck_on_legs
from idfra.agents.offline.keywords import has_trait
from idfra.agents.offline.orientations import long_x, long_y, native
from idfra.agents.offline.roles import (
    is_beam,
    is_compact,
    is_cube,
    is_flat,
    is_panel,
    pick_beam,
    pick_cube,
    pick_deck,
    thinness,
    top_area,
    width,
)
from idfra.agents.offline.scene import GAP_MM, Scene, Unbuildable, spread
from idfra.geometry import GROUND


@dataclass(frozen=True)
class TableProportions:
    # chairs stand this far beyond the gap around the top, and are this wide at most
    chair_clearance_mm: float = 20.0
    chair_max_width_mm: float = 40.0
    # the bench may overhang the top by this much in all, and stands beyond the chairs
    bench_overhang_mm: float = 30.0
    bench_clearance_mm: float = 40.0
    # the centrepiece is at most this share of the top's narrow side
    centrepiece_width_ratio: float = 0.5


@dataclass(frozen=True)
class SeatProportions:
    # a seat at least this thick goes straight on the table
    thick_seat_mm: float = 20.0
    # feet and armrests fit under the seat's depth with this much to spare
    fit_slack_mm: float = 1.0
    turn_tolerance_mm: float = 0.5
    # a beam backrest may overhang the seat by this much in all
    backrest_overhang_mm: float = 10.0
    # at most this many cushions, this much apart beyond the gap, this far in from the arms
    cushions: int = 3
    cushion_spacing_mm: float = 1.0
    cushion_margin_mm: float = 2.0


@dataclass(frozen=True)
class PianoProportions:
    # the keyboard and lid may overhang the body by this much in all
    overhang_mm: float = 10.0
    # small parts (a music stand, bench cubes) are this wide at most
    small_part_max_width_mm: float = 30.0
    bench_part_max_width_mm: float = 40.0
    # candlesticks fit on the lid with this much to spare, this far clear of the music stand
    fit_slack_mm: float = 1.0
    candle_clearance_mm: float = 1.0
    # the bench stands this far in front of the body beyond the gap; its two cubes this far apart
    bench_clearance_mm: float = 15.0
    bench_half_spacing_mm: float = 16.0


TABLE_PROPORTIONS = TableProportions()
SEAT_PROPORTIONS = SeatProportions()
PIANO_PROPORTIONS = PianoProportions()


def table(scene: Scene, variant: int) -> None:
    """A top on legs; for a set, seats around it; small things on the top."""
    p = TABLE_PROPORTIONS
    top_type = pick_deck(scene)
    if top_type is None:
        raise Unbuildable("no table top")
    top = long_x(top_type)
    counts = (4, 3, 2, 1) if variant == 0 else (2, 1, 4)
    board = deck_on_legs(scene, top, deck_name="table top", deck_role="deck", counts=counts)
    with_seats = has_trait(scene.target, "seated_table")
    if with_seats or variant > 0:
        spots = [
            (0.0, -(top.dy / 2.0 + GAP_MM + p.chair_clearance_mm)),
            (0.0, top.dy / 2.0 + GAP_MM + p.chair_clearance_mm),
            (-(top.dx / 2.0 + GAP_MM + p.chair_clearance_mm), 0.0),
            (top.dx / 2.0 + GAP_MM + p.chair_clearance_mm, 0.0),
        ]
        for k, (x, y) in enumerate(spots):
            seat = pick_cube(scene, max_width=p.chair_max_width_mm) or pick_cube(scene)
            if seat is None:
                break
            part = native(seat)
            sx = x + (math.copysign(part.dx / 2.0 - p.chair_clearance_mm, x) if x else 0.0)
            sy = y + (math.copysign(part.dy / 2.0 - p.chair_clearance_mm, y) if y else 0.0)
            scene.try_put(part, sx, sy, f"chair {k + 1}", "seat", on=GROUND)
        bench = pick_beam(scene, max_length=top.dx + p.bench_overhang_mm)
        if bench is not None:
            part = long_x(bench)
            y = -(top.dy / 2.0 + GAP_MM + p.bench_clearance_mm + GAP_MM + part.dy / 2.0)
            scene.try_put(part, 0.0, y, "bench", "seat", on=GROUND)
    # a vase or a lamp in the middle of the top
    small = pick_cube(scene, max_width=min(top.dx, top.dy) * p.centrepiece_width_ratio)
    if small is not None:
        scene.try_put(native(small), board.x, board.y, "centrepiece", "detail", on=board)


def seat(scene: Scene, variant: int) -> None:
    """A seat on feet, a backrest behind it, armrests and cushions."""
    p = SEAT_PROPORTIONS
    seat_type = scene.pool.pick(
        lambda t: (is_flat(t) or is_beam(t)) and not is_panel(t), key=lambda t: width(t)
    )
    if seat_type is None:
        raise Unbuildable("no seat")
    seat_part = long_x(seat_type)
    foot = scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and thinness(t) <= seat_part.dy + p.fit_slack_mm,
        key=lambda t: (max(t.extents_mm[:2]) <= seat_part.dy + p.fit_slack_mm, top_area(t)),
        n=2,
    )
    # a thick seat sits on the table (a low stack builds more reliably); a thin one on feet
    on_feet = foot is not None and (variant == 1 or seat_part.dz < p.thick_seat_mm)
    if on_feet and foot is not None:
        part = long_y(foot)
        if part.dy > seat_part.dy + p.turn_tolerance_mm:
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
        back = pick_beam(scene, max_length=seat_part.dx + p.backrest_overhang_mm)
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
        part = long_y(arm) if long_y(arm).dy <= seat_part.dy + p.turn_tolerance_mm else native(arm)
        x = side * (seat_part.dx / 2.0 - part.dx / 2.0)
        scene.try_put(part, x, board.y, ["left armrest", "right armrest"][k], "cushion", on=board)
    arms = [b for b in scene.placed if b.name.endswith("armrest")]
    inner = seat_part.dx - 2 * (max((b.part.dx for b in arms), default=0.0) + GAP_MM)
    pillow = pick_cube(scene, max_width=seat_part.dy)
    if pillow is not None:
        n = min(
            p.cushions, int((inner + GAP_MM) // (width(pillow) + GAP_MM + p.cushion_spacing_mm))
        )
        for k, x in enumerate(spread(n, inner - width(pillow) - p.cushion_margin_mm)):
            t = pick_cube(scene, max_width=seat_part.dy)
            if t is None:
                break
            scene.try_put(native(t), x, 0.0, f"cushion {k + 1}", "cushion", on=board)


def piano(scene: Scene, variant: int) -> None:
    """A body on short legs, a keyboard at the front, a lid behind, a bench in front."""
    p = PIANO_PROPORTIONS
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
    keys = pick_beam(scene, max_length=body.dx + p.overhang_mm)
    if keys is not None:
        part = long_x(keys)
        scene.try_put(part, 0.0, -(body.dy / 2.0 - part.dy / 2.0), "keyboard", "keys", on=board)
    lid = pick_beam(scene, max_length=body.dx + p.overhang_mm) or pick_cube(scene, largest=True)
    lid_placed = None
    if lid is not None:
        part = long_x(lid)
        lid_placed = scene.try_put(
            part, 0.0, body.dy / 2.0 - part.dy / 2.0, "lid", "detail", on=board
        )
    stand = scene.pool.pick(
        lambda t: is_compact(t) and not is_flat(t) and not is_cube(t), key=lambda t: -top_area(t)
    ) or pick_cube(scene, max_width=p.small_part_max_width_mm)
    if stand is not None and lid_placed is not None:
        scene.try_put(long_x(stand), 0.0, lid_placed.y, "music stand", "detail")
    if lid_placed is not None:
        # candlesticks on the lid, either side of the music stand
        stand_half = max(
            (b.part.dx / 2.0 for b in scene.placed if b.name == "music stand"), default=0.0
        )
        for k, side in enumerate((-1.0, 1.0)):
            candle = pick_cube(scene, max_width=lid_placed.part.dy + p.fit_slack_mm)
            if candle is None:
                break
            x = side * (stand_half + GAP_MM + width(candle) / 2.0 + p.candle_clearance_mm)
            scene.try_put(
                native(candle), x, lid_placed.y, f"candlestick {k + 1}", "detail", on=lid_placed
            )
    bench_y = board.y - body.dy / 2.0 - GAP_MM - p.bench_clearance_mm
    pair = pick_cube(scene, max_width=p.bench_part_max_width_mm, n=2)
    bench_xs = (0.0,) if pair is None else (-p.bench_half_spacing_mm, p.bench_half_spacing_mm)
    for k, x in enumerate(bench_xs):
        bench = pick_cube(scene, max_width=p.bench_part_max_width_mm)
        if bench is None:
            break
        part = long_x(bench)
        scene.try_put(part, x, bench_y - part.dy / 2.0, f"bench {k + 1}", "seat", on=GROUND)


TABLE = Archetype("table", table, 2, TABLE_PROPORTIONS)
SEAT = Archetype("seat", seat, 2, SEAT_PROPORTIONS)
PIANO = Archetype("piano", piano, 2, PIANO_PROPORTIONS)
