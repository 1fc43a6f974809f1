"""Failure patterns: what went wrong in one iteration, normalised so repeats share a key.

A pattern names the block by its size as placed (horizontal sides, smaller first, then
its height), its yaw (cuboids only, modulo 90°, to the nearest ``YAW_BUCKET_DEG``) and
what it stood on (the table, or the sizes of its supports and how far inside their edge
its centre lies). So "a 25x25x50 post standing
on a 90x70x20 slab toppled" is one key however often, in whichever run, it happens.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from shapely.geometry import Point
from shapely.ops import unary_union

from idfra.blocks import BlockSet, Shape, format_mm
from idfra.config import PLACE_TOL_MM, PLACE_TOL_RAD
from idfra.geometry import GROUND, analyse, footprint, resolve_heights
from idfra.inventory import allocate
from idfra.plan import AssemblyPlan, PlacedBlock

# yaws are compared in steps of this many degrees
YAW_BUCKET_DEG = 15.0
# how far a block's centre lies inside its support's edge, in steps of this (mm), up to the max
MARGIN_BUCKET_MM = 5.0
MAX_MARGIN_MM = 20.0

MISSING = "missing"  # the block type does not exist in the set
OVERUSED = "overused"  # the type exists, but the plan asks for more than there are
TOPPLED = "toppled"  # the robot's build left it turned over
KNOCKED = "knocked"  # the robot's build left it off its place
UNSTABLE = "unstable"  # it drifted under gravity in the check
EVENT = "event"  # something the executor reported while building it
# kinds that describe a placement (what a move can repeat); the others describe the set
PLACEMENT_KINDS = frozenset({TOPPLED, KNOCKED, UNSTABLE, EVENT})


@dataclass(frozen=True)
class Evidence:
    """Where a pattern was seen."""

    blockset: str
    run: str
    iteration: int
    block: int | None
    block_name: str
    event: str


@dataclass(frozen=True)
class Observation:
    """One failure pattern seen once: its key, a line for people and prompts, evidence."""

    key: str
    kind: str
    text: str
    placement: str | None
    block_types: tuple[str, ...]
    evidence: Evidence


def type_label(extents_mm: Sequence[float], shape: Shape | str) -> str:
    """A block type by its sorted sides, however it is turned: ``25x25x50-cuboid``."""
    sides = sorted(extents_mm)
    return "x".join(format_mm(round(s, 1)) for s in sides) + f"-{Shape(shape).value}"


def size_as_placed(block: PlacedBlock) -> str:
    """``25x25x50``: the horizontal sides, smaller first, then the height."""
    x, y, z = block.extents_mm
    a, b = sorted((x, y))
    return f"{format_mm(round(a, 1))}x{format_mm(round(b, 1))}x{format_mm(round(z, 1))}"


def yaw_bucket(block: PlacedBlock) -> int:
    """The yaw that matters for the pattern: none for cylinders and square tops."""
    x, y, _ = block.extents_mm
    if block.shape is Shape.CYLINDER or abs(x - y) < 1e-6:
        return 0
    yaw = block.yaw % 90.0
    bucket = round(yaw / YAW_BUCKET_DEG) * YAW_BUCKET_DEG
    return int(bucket % 90.0)


def _noun(block: PlacedBlock) -> str:
    x, y, z = block.extents_mm
    if block.shape is Shape.CYLINDER:
        return "disc" if z < 0.6 * x else "cylinder"
    if z >= 1.5 * max(x, y):
        return "column"
    if z <= 0.6 * min(x, y):
        return "slab"
    if max(x, y) >= 2.5 * min(x, y):
        return "plank"
    return "block"


def describe_block(block: PlacedBlock) -> str:
    """``a 25x25x50 column`` (with the yaw when it matters)."""
    yaw = yaw_bucket(block)
    text = f"a {size_as_placed(block)} {_noun(block)}"
    return text + (f" at a yaw of {yaw}°" if yaw else "")


def support_margin(block: PlacedBlock, below: Sequence[PlacedBlock]) -> int:
    """How far (mm, in steps of ``MARGIN_BUCKET_MM``, at most ``MAX_MARGIN_MM``) the block's
    centre lies inside the edge of what holds it up: a cube centred on a cube and one
    pushed to its edge are different patterns."""
    hull = unary_union([footprint(b) for b in below]).convex_hull
    centre = Point(block.position.x, block.position.y)
    inside = hull.exterior.distance(centre) if hull.contains(centre) else 0.0
    bucket = int(inside // MARGIN_BUCKET_MM) * int(MARGIN_BUCKET_MM)
    return min(bucket, int(MAX_MARGIN_MM))


@dataclass(frozen=True)
class Placement:
    """A plan block's pattern: its size as placed, its yaw and what it stands on."""

    key: str
    text: str
    block_types: tuple[str, ...]


def placements(plan: AssemblyPlan) -> list[Placement]:
    """Every block's placement pattern, in plan order (heights resolved first)."""
    resolved = resolve_heights(plan)
    geometry = analyse(resolved)
    out: list[Placement] = []
    for block, geo in zip(resolved.blocks, geometry, strict=True):
        below = [resolved.blocks[s] for s in geo.supports if isinstance(s, int)]
        if below:
            margin = support_margin(block, below)
            support_key = "+".join(sorted(size_as_placed(b) for b in below))
            support_key += f"|margin {margin}"
            support_text = " and ".join(sorted({describe_block(b) for b in below}))
            if margin < MARGIN_BUCKET_MM:
                support_text += " near its edge"
        elif GROUND in geo.supports:
            support_key, support_text = "table", "the table"
        else:
            support_key, support_text = "nothing", "nothing"
        key = f"{size_as_placed(block)}|yaw {yaw_bucket(block)}|on {support_key}"
        types = tuple(sorted({type_label(b.extents_mm, b.shape) for b in [block, *below]}))
        out.append(Placement(key, f"{describe_block(block)} standing on {support_text}", types))
    return out


def _missing(plan: AssemblyPlan, blockset: BlockSet, run: str, iteration: int) -> list[Observation]:
    allocation = allocate(plan, blockset)
    existing = {type_label(t.extents_mm, t.shape): t for t in blockset.types}
    out = []
    for block, alloc in zip(plan.blocks, allocation.blocks, strict=True):
        if not alloc.missing:
            continue
        label = type_label(block.extents_mm, block.shape)
        evidence = Evidence(blockset.name, run, iteration, alloc.index, block.name, "missing")
        known = existing.get(label)
        if known is None:
            out.append(
                Observation(
                    f"{MISSING}|set {blockset.name}|{label}",
                    MISSING,
                    f"block type {label} does not exist in set {blockset.name}",
                    None,
                    (label,),
                    evidence,
                )
            )
        else:
            out.append(
                Observation(
                    f"{OVERUSED}|set {blockset.name}|{label}",
                    OVERUSED,
                    f"set {blockset.name} has only {known.count} of {label}; a plan asked for more",
                    None,
                    (label,),
                    evidence,
                )
            )
    return out


def observe(
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    run: str,
    iteration: int,
    drifts_mm: Sequence[float | None] = (),
    outcomes: Sequence[object] = (),
    events: Sequence[dict[str, Any]] = (),
) -> list[Observation]:
    """Every failure pattern of one iteration.

    Args:
        drifts_mm: per plan block, how far it moved under gravity in the check.
        outcomes: the robot build's per-block outcomes (``index``, ``error_mm``,
            ``orientation_error_rad``, ``ok``), when the robot built it.
        events: the executor's events (``type``, ``block``, ``detail``).
    """
    resolved = resolve_heights(plan)
    found = _missing(resolved, blockset, run, iteration)
    missing_steps = {o.evidence.block for o in found}
    where = placements(resolved)
    names = [b.name for b in resolved.blocks]

    def seen(index: int, kind: str, what: str, event: str) -> None:
        if not 0 <= index < len(where) or index in missing_steps:
            return
        place = where[index]
        label = f"{kind} {event}" if kind == EVENT else kind
        found.append(
            Observation(
                f"{label}|{place.key}",
                kind,
                f"{place.text} {what}",
                place.key,
                place.block_types,
                Evidence(blockset.name, run, iteration, index, names[index], event),
            )
        )

    for index, drift in enumerate(drifts_mm):
        if drift is not None and drift > PLACE_TOL_MM:
            seen(index, UNSTABLE, "moved under gravity in the stability check", "unstable")
    for outcome in outcomes:
        step = getattr(outcome, "index", None)
        error = getattr(outcome, "error_mm", None)
        angle = getattr(outcome, "orientation_error_rad", None)
        if not isinstance(step, int) or getattr(outcome, "ok", True) or error is None:
            continue
        if angle is not None and angle > PLACE_TOL_RAD:
            seen(step, TOPPLED, "toppled during the robot's build", "toppled")
        else:
            seen(step, KNOCKED, f"ended {error:.0f} mm off its place in the robot's build", "moved")
    for event in events:
        block = event.get("block")
        kind = str(event.get("type") or "event")
        if isinstance(block, int):
            seen(block, EVENT, f"caused '{kind.replace('_', ' ')}' during placement", kind)
    return found
