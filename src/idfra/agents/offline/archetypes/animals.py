"""Animals: a quadruped on four legs, a fish (or bird, or plane) on two stands."""

from __future__ import annotations

from dataclasses import dataclass

from idfra.agents.offline.archetypes.archetype import Archetype
from idfra.agents.offline.compose import deck_on_legs
from idfra.agents.offline.keywords import has_trait
from idfra.agents.offline.orientations import long_x, native
from idfra.agents.offline.roles import pick_beam, pick_cube, pick_deck, pick_legs, pick_post, width
from idfra.agents.offline.scene import GAP_MM, Placed, Scene, Unbuildable


@dataclass(frozen=True)
class QuadrupedProportions:
    """Sizes of a quadruped's parts, relative to its body where they are ratios."""

    # necks, heads, tails and back details are at most this share of the body's narrow side
    limb_width_ratio: float = 0.45
    # with no neck, the head sits this far behind the body's front end
    head_inset_mm: float = 14.0
    # back details: this many, the second pair this share of the body's depth off-centre
    back_details: int = 2
    back_offset_ratio: float = 0.25


@dataclass(frozen=True)
class FishProportions:
    """Sizes of a fish's parts, relative to its body where they are ratios."""

    # the stands stand this share of the half-length from the middle
    stand_spread_ratio: float = 0.6
    # fins, the head and the tail are at most the body's depth plus this
    fit_slack_mm: float = 1.0


QUADRUPED_PROPORTIONS = QuadrupedProportions()
FISH_PROPORTIONS = FishProportions()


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
    p = QUADRUPED_PROPORTIONS
    long_neck = has_trait(scene.target, "long_neck")
    half = body.dx / 2.0
    head_at = half - p.head_inset_mm  # front end of the body
    neck: list[Placed] = []
    post = (
        pick_post(scene, max_width=min(body.dx, body.dy) * p.limb_width_ratio)
        if long_neck
        else None
    )
    if post is not None:
        x = half - width(post) / 2.0
        got = scene.try_put(native(post), x, 0.0, "neck", "neck")
        if got is not None:
            neck.append(got)
            head_at = x
    cube = pick_cube(scene, max_width=min(body.dx, body.dy) * p.limb_width_ratio)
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
            t = pick_cube(scene, max_width=min(body.dx, body.dy) * p.limb_width_ratio)
            if t is None:
                break
            got = scene.try_put(native(t), x, 0.0, name, role)
            if got is None:
                break
            neck.append(got)
        head_at = x
    tail = pick_cube(scene, max_width=min(body.dx, body.dy) * p.limb_width_ratio)
    tail_x = -half
    if tail is not None:
        tail_x = -half + width(tail) / 2.0
        got = scene.try_put(native(tail), tail_x, 0.0, "tail", "tail", on=trunk)
        if got is None:
            tail_x = -half
    # details along the back, between the tail and the neck
    names = ["wool", "hump", "saddle"] if has_trait(scene.target, "woolly") else ["spot"]
    for k in range(p.back_details):
        t = pick_cube(scene, max_width=min(body.dx, body.dy) * p.limb_width_ratio)
        if t is None:
            break
        mid = (tail_x + head_at) / 2.0
        for y in (
            (0.0,) if k == 0 else (body.dy * p.back_offset_ratio, -body.dy * p.back_offset_ratio)
        ):
            if scene.try_put(
                native(t), mid, y, f"{names[k % len(names)]} {k + 1}", "detail", on=trunk
            ):
                break
    del trunk


def fish(scene: Scene, variant: int) -> None:
    """A long body on two stands, a head at the front, a dorsal fin, a raised tail."""
    p = FISH_PROPORTIONS
    body_type = pick_beam(scene) or pick_deck(scene, cuboid_only=True)
    if body_type is None:
        raise Unbuildable("no body")
    body = long_x(body_type)
    stand = pick_legs(scene, 2, None)
    half = body.dx / 2.0
    if stand is not None and variant == 0:
        part = native(stand)
        ox = max(half * p.stand_spread_ratio, part.dx / 2.0 + GAP_MM)
        if ox + part.dx / 2.0 > half:
            ox = half - part.dx / 2.0
        names = ["rear stand", "front stand"]
        scene.put(part, -ox, 0.0, names[0], "leg")
        scene.put(part, ox, 0.0, names[1], "leg")
    body_placed = scene.put(body, 0.0, 0.0, "body", "body")
    fin = pick_post(scene, max_width=body.dy + p.fit_slack_mm) or pick_cube(
        scene, max_width=body.dy + p.fit_slack_mm
    )
    if fin is not None:
        scene.try_put(native(fin), 0.0, 0.0, "dorsal fin", "fin", on=body_placed)
    head = pick_cube(scene, max_width=body.dy + p.fit_slack_mm)
    if head is not None:
        scene.try_put(native(head), half - width(head) / 2.0, 0.0, "head", "head", on=body_placed)
    for name in ("tail", "tail fin"):
        tail = pick_cube(scene, max_width=body.dy + p.fit_slack_mm)
        if tail is None:
            break
        scene.try_put(native(tail), -half + width(tail) / 2.0, 0.0, name, "tail")


QUADRUPED = Archetype("quadruped", quadruped, 3, QUADRUPED_PROPORTIONS)
FISH = Archetype("fish", fish, 2, FISH_PROPORTIONS)
