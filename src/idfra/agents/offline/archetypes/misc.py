"""The other archetypes (a stack, a fan, a garden, a humanoid) and the last-resort layouts."""

from __future__ import annotations

from dataclasses import dataclass

from idfra.agents.offline.archetypes.archetype import Archetype
from idfra.agents.offline.colors import BUN_TOP, BURGER_LAYERS
from idfra.agents.offline.compose import on_ground_free, ring_on
from idfra.agents.offline.keywords import has_trait
from idfra.agents.offline.orientations import laid_long_x, long_x, native
from idfra.agents.offline.roles import (
    is_beam,
    is_compact,
    is_cube,
    is_flat,
    is_panel,
    is_upright,
    pick_beam,
    pick_cube,
    pick_deck,
    pick_legs,
    pick_post,
    thinness,
    top_area,
    width,
)
from idfra.agents.offline.scene import GAP_MM, Placed, Scene, Unbuildable, spread
from idfra.blocks import BlockType, Shape
from idfra.config import BUILD_AREA_HALF_MM
from idfra.geometry import GROUND


@dataclass(frozen=True)
class StackProportions:
    # a layer is this wide at least
    min_layer_width_mm: float = 30.0
    # a burger's top bun: a piece at least this share of its width tall
    bun_height_ratio: float = 0.4
    # a square slice turns this far, corners out
    slice_yaw_deg: float = 45.0
    # candles on the top layer
    candles: int = 4


@dataclass(frozen=True)
class FanProportions:
    # the mount rod, and the motor and light cubes, are this wide at most
    mount_max_width_mm: float = 30.0
    hub_max_width_mm: float = 40.0
    # at most this many blade pairs, spread over a half turn
    blade_pairs: int = 3
    half_turn_deg: float = 180.0


@dataclass(frozen=True)
class GardenProportions:
    # a ground slab: at least this much top area, this many times the next flat block's
    min_ground_area_mm2: float = 8000.0
    ground_dominance: float = 2.0
    # trees away from a ground slab spread over the build area less this margin
    open_span_margin_mm: float = 20.0
    # at most this many trees, over this share of the span
    trees: int = 3
    tree_span_ratio: float = 0.5
    # fruits and bushes are this wide at most
    fruit_max_width_mm: float = 30.0
    bush_max_width_mm: float = 40.0
    # this many bushes, this far in from the ground's edge or this far out on the table
    bushes: int = 2
    bush_inset_mm: float = 3.0
    bush_offset_mm: float = 60.0


@dataclass(frozen=True)
class HumanoidProportions:
    # sturdy legs: at least this share of the hips' depth thick, this tall, and at most
    # this share of the hips' length wide
    leg_depth_ratio: float = 0.5
    min_leg_height_mm: float = 25.0
    leg_width_ratio: float = 0.6
    # legs stand this far beyond the gap apart, at most this far from the middle
    leg_clearance_mm: float = 2.5
    max_leg_offset_mm: float = 30.0
    # twin torso posts stand this far beyond the gap apart
    torso_clearance_mm: float = 0.5
    # the head and hands are this wide at most
    head_max_width_mm: float = 40.0
    hand_max_width_mm: float = 30.0
    # an antenna goes on a head whose top is this high at most
    antenna_max_head_top_mm: float = 170.0


STACK_PROPORTIONS = StackProportions()
FAN_PROPORTIONS = FanProportions()
GARDEN_PROPORTIONS = GardenProportions()
HUMANOID_PROPORTIONS = HumanoidProportions()


def stack(scene: Scene, variant: int) -> None:
    """Layers centred on each other, widest at the bottom (a burger, a cake, a pyramid)."""
    p = STACK_PROPORTIONS
    burger = has_trait(scene.target, "burger")
    cake = has_trait(scene.target, "cake")

    def layerable(t: BlockType) -> bool:
        return (is_flat(t) or is_compact(t)) and not is_beam(t) and width(t) >= p.min_layer_width_mm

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
        domes = [
            t for t in rest if not is_flat(t) or t.extents_mm[2] >= p.bun_height_ratio * width(t)
        ]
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
                yaw = p.slice_yaw_deg  # a cheese slice, corners out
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
        ring_on(scene, placed[-1], candles, name="candle", role="detail", count=p.candles)


def fan(scene: Scene, variant: int) -> None:
    """A mount, a motor hub, crossed blades, a cap."""
    p = FAN_PROPORTIONS
    blades = [t for t in scene.pool.remaining() if is_beam(t) and not is_panel(t)]
    blade_type = max(blades, key=lambda t: (scene.pool.left(t), width(t)), default=None)
    if blade_type is None:
        blade_type = pick_deck(scene)
    if blade_type is None:
        raise Unbuildable("no blades")
    mount = pick_post(scene, max_width=p.mount_max_width_mm)
    if mount is not None and variant == 0:
        scene.put(native(mount), 0.0, 0.0, "mount rod", "hub")
    hub = pick_cube(scene, max_width=p.hub_max_width_mm)
    if hub is not None:
        scene.try_put(native(hub), 0.0, 0.0, "motor", "hub")
    n = min(p.blade_pairs, scene.pool.left(blade_type))
    for k in range(n):
        yaw = p.half_turn_deg * k / n
        if (
            scene.try_put(long_x(blade_type), 0.0, 0.0, f"blade pair {k + 1}", "blade", yaw=yaw)
            is None
        ):
            break
    cap = pick_cube(scene, max_width=p.hub_max_width_mm)
    if cap is not None:
        scene.try_put(native(cap), 0.0, 0.0, "light", "hub")
    if not scene.placed:
        raise Unbuildable("no fan")


def garden(scene: Scene, variant: int) -> None:
    """A ground slab with trees: a trunk, a canopy and fruit on each."""
    p = GARDEN_PROPORTIONS
    flats = sorted((t for t in scene.pool.remaining() if is_flat(t)), key=lambda t: -top_area(t))
    ground: Placed | None = None
    dominant = flats and (
        len(flats) == 1 or top_area(flats[0]) >= p.ground_dominance * top_area(flats[1])
    )
    if dominant and top_area(flats[0]) >= p.min_ground_area_mm2 and variant == 0:
        ground = scene.put(long_x(flats[0]), 0.0, 0.0, "ground", "ground")
    span_x = ground.part.dx if ground else 2 * BUILD_AREA_HALF_MM - p.open_span_margin_mm
    trunks = [
        t
        for t in scene.pool.remaining()
        if (is_upright(t) or (t.shape is Shape.CYLINDER and not is_flat(t))) and not is_beam(t)
    ]
    trunks.sort(key=lambda t: (t.shape is not Shape.CYLINDER, -top_area(t)))
    canopies = [t for t in scene.pool.remaining() if is_flat(t)]
    canopies.sort(key=lambda t: -top_area(t))
    n_trees = min(p.trees, sum(scene.pool.left(t) for t in trunks)) if trunks else 0
    if n_trees == 0:
        raise Unbuildable("no trunks")
    placed_trees = 0
    xs = spread(n_trees, span_x * p.tree_span_ratio) if n_trees > 1 else [0.0]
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
        fruit = pick_cube(scene, max_width=p.fruit_max_width_mm)
        if fruit is not None and crown is not None:
            scene.try_put(native(fruit), x, 0.0, f"fruit {k + 1}", "fruit")
    if placed_trees == 0:
        raise Unbuildable("no tree fits")
    for k in range(p.bushes):
        bush = pick_cube(scene, max_width=p.bush_max_width_mm)
        if bush is None:
            break
        y = (
            (ground.part.dy / 2.0 - width(bush) / 2.0 - p.bush_inset_mm)
            if ground
            else p.bush_offset_mm
        )
        scene.try_put(native(bush), 0.0, -y, f"bush {k + 1}", "canopy", on=ground or GROUND)


def humanoid(scene: Scene, variant: int) -> None:
    """Two legs, hips, a torso, shoulders with hands, a head."""
    p = HUMANOID_PROPORTIONS
    hips_type = pick_deck(scene) or pick_beam(scene)
    if hips_type is None:
        raise Unbuildable("no hips")
    hips = long_x(hips_type)

    def sturdy(t: BlockType) -> bool:
        # legs at least half as deep as the hips, so the hips do not rock on them
        return (
            thinness(t) >= p.leg_depth_ratio * hips.dy
            and t.extents_mm[2] >= p.min_leg_height_mm
            and width(t) <= p.leg_width_ratio * hips.dx
        )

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
    ox = max(
        leg.dx / 2.0 + GAP_MM / 2.0 + p.leg_clearance_mm,
        min(hips.dx / 2.0 - leg.dx / 2.0, p.max_leg_offset_mm),
    )
    scene.put(leg, -ox, 0.0, "left leg", "leg")
    scene.put(leg, ox, 0.0, "right leg", "leg")
    board = scene.put(hips, 0.0, 0.0, "hips", "torso")
    # a torso of two posts side by side carries the shoulders steadily; else one block
    twin = pick_post(scene, max_width=(hips.dx - GAP_MM) / 2.0, n=2)
    torso: list[Placed] = []
    if twin is not None:
        part = native(twin)
        tx = part.dx / 2.0 + GAP_MM / 2.0 + p.torso_clearance_mm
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
    head_type = pick_cube(scene, max_width=p.head_max_width_mm) or pick_cube(scene)
    head = None
    if head_type is not None and (holder.part.dx >= width(head_type) or len(torso) == 1):
        head = scene.try_put(native(head_type), 0.0, 0.0, "head", "head", on=holder)
    if holder.name.startswith("shoulders"):
        for k, side in enumerate((-1.0, 1.0)):
            hand = pick_cube(scene, max_width=p.hand_max_width_mm)
            if hand is None:
                break
            x = side * (holder.part.dx / 2.0 - width(hand) / 2.0)
            scene.try_put(native(hand), x, 0.0, ["left hand", "right hand"][k], "arm", on=holder)
    if head is not None and head.top <= p.antenna_max_head_top_mm:
        antenna = scene.pool.pick(
            lambda t: is_cube(t) and width(t) <= head.part.dx, key=lambda t: -top_area(t)
        )
        if antenna is not None:
            scene.try_put(native(antenna), 0.0, 0.0, "antenna", "detail", on=head)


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


STACK = Archetype("stack", stack, 2, STACK_PROPORTIONS)
FAN = Archetype("fan", fan, 2, FAN_PROPORTIONS)
GARDEN = Archetype("garden", garden, 2, GARDEN_PROPORTIONS)
HUMANOID = Archetype("humanoid", humanoid, 2, HUMANOID_PROPORTIONS)
