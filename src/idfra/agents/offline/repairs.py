"""Plan repairs the offline Replanner tries: each takes a plan (z resolved) and returns one.

All of them keep the build order and re-seat heights from the supports afterwards
("snap"), so no repair leaves a block floating or sunk into another.
"""

from __future__ import annotations

import math
from collections import Counter
from collections.abc import Iterable

from shapely.ops import unary_union

from idfra.agents.offline.diagnosis import free_counts
from idfra.agents.offline.orientations import Part
from idfra.agents.offline.scene import GAP_MM, make_block
from idfra.blocks import BlockSet, BlockType, Shape
from idfra.config import BUILD_AREA_HALF_MM, CONTACT_TOL_MM
from idfra.geometry import GROUND, analyse, footprint, resolve_heights
from idfra.inventory import allocate
from idfra.plan import AssemblyPlan, PlacedBlock

# extra clearance a repair leaves when it separates blocks (beyond the design gap)
SEPARATE_MARGIN_MM = 1.0
# penalties (mm-equivalent) when substituting a block of another shape or orientation
SHAPE_PENALTY_MM = 15.0
REORIENT_PENALTY_MM = 10.0


def snap(plan: AssemblyPlan) -> AssemblyPlan:
    """Every z from the supports below, in build order."""
    cleared = [
        b.model_copy(update={"position": b.position.model_copy(update={"z": None})})
        for b in plan.blocks
    ]
    return resolve_heights(plan.model_copy(update={"blocks": cleared}))


def supports_of(plan: AssemblyPlan) -> list[list[int | str]]:
    return [g.supports for g in analyse(resolve_heights(plan))]


def dependents(plan: AssemblyPlan, index: int) -> set[int]:
    """Blocks resting, directly or through others, on block ``index``."""
    supports = supports_of(plan)
    found: set[int] = set()
    frontier = {index}
    while frontier:
        nxt = set()
        for j, sup in enumerate(supports):
            if j not in found and j != index and any(s in frontier for s in sup):
                nxt.add(j)
        found |= nxt
        frontier = nxt
    return found


def moved(block: PlacedBlock, dx: float, dy: float) -> PlacedBlock:
    position = block.position.model_copy(
        update={"x": round(block.position.x + dx, 3), "y": round(block.position.y + dy, 3)}
    )
    return block.model_copy(update={"position": position})


def shift_group(plan: AssemblyPlan, index: int, dx: float, dy: float) -> AssemblyPlan:
    """Move a block and everything resting on it by (dx, dy), then snap."""
    group = {index} | dependents(plan, index)
    blocks = [moved(b, dx, dy) if i in group else b for i, b in enumerate(plan.blocks)]
    return snap(plan.model_copy(update={"blocks": blocks}))


def drop(plan: AssemblyPlan, indices: Iterable[int]) -> AssemblyPlan:
    """Remove blocks; what rested on them comes down onto what is below (snap)."""
    gone = set(indices)
    blocks = [b for i, b in enumerate(plan.blocks) if i not in gone]
    return snap(plan.model_copy(update={"blocks": blocks}))


def drop_with_dependents(plan: AssemblyPlan, index: int) -> AssemblyPlan:
    return drop(plan, {index} | dependents(plan, index))


def recentre_on_support(plan: AssemblyPlan, index: int) -> AssemblyPlan:
    """Move a block (and what rests on it) so its footprint lies over its supports."""
    resolved = resolve_heights(plan)
    supports: list[int | str] = [s for s in supports_of(resolved)[index] if s != GROUND]
    if not supports:
        below = _blocks_below(resolved, index)
        if not below:
            return resolved
        supports = list(below)
    region = unary_union([footprint(resolved.blocks[int(s)]) for s in supports]).convex_hull
    mine = footprint(resolved.blocks[index])
    hx0, hy0, hx1, hy1 = region.bounds
    bx0, by0, bx1, by1 = mine.bounds
    dx = _fit_axis(bx0, bx1, hx0, hx1)
    dy = _fit_axis(by0, by1, hy0, hy1)
    if abs(dx) < 1e-6 and abs(dy) < 1e-6:
        # already inside the box of its supports: go to their centre instead
        cx, cy = region.centroid.x, region.centroid.y
        dx, dy = cx - resolved.blocks[index].position.x, cy - resolved.blocks[index].position.y
    return shift_group(resolved, index, dx, dy)


def _fit_axis(b0: float, b1: float, h0: float, h1: float) -> float:
    """The smallest shift that puts [b0, b1] inside [h0, h1] (or centres it if wider)."""
    if b1 - b0 >= h1 - h0:
        return (h0 + h1) / 2.0 - (b0 + b1) / 2.0
    if b0 < h0:
        return h0 - b0
    if b1 > h1:
        return h1 - b1
    return 0.0


def _blocks_below(plan: AssemblyPlan, index: int) -> list[int]:
    """Earlier blocks under this one's footprint (what it should rest on)."""
    mine = footprint(plan.blocks[index])
    out = []
    for j in range(index):
        if footprint(plan.blocks[j]).intersection(mine).area > 1.0:
            out.append(j)
    return out


def separate(plan: AssemblyPlan, index: int, gap: float = GAP_MM) -> AssemblyPlan:
    """Push a block (and what rests on it) away from its side neighbours to a clear gap."""
    resolved = resolve_heights(plan)
    me = resolved.blocks[index]
    mine = footprint(me)
    bottom, top = _z_range(me)
    dx = dy = 0.0
    group = {index} | dependents(resolved, index)
    for j, other in enumerate(resolved.blocks):
        if j in group:
            continue
        o_bottom, o_top = _z_range(other)
        if min(top, o_top) - max(bottom, o_bottom) <= CONTACT_TOL_MM:
            continue
        theirs = footprint(other)
        distance = mine.distance(theirs)
        need = gap + SEPARATE_MARGIN_MM - distance
        if theirs.intersects(mine):
            overlap = mine.intersection(theirs)
            w = overlap.bounds[2] - overlap.bounds[0]
            h = overlap.bounds[3] - overlap.bounds[1]
            need = min(w, h) + gap + SEPARATE_MARGIN_MM
        if need <= 0:
            continue
        ux, uy = me.position.x - other.position.x, me.position.y - other.position.y
        norm = math.hypot(ux, uy)
        if norm < 1e-6:
            ux, uy, norm = 1.0, 0.0, 1.0
        # along the axis that separates them soonest
        if abs(ux) >= abs(uy):
            dx += math.copysign(need, ux)
        else:
            dy += math.copysign(need, uy)
    if dx == 0 and dy == 0:
        return resolved
    return shift_group(resolved, index, dx, dy)


def _z_range(block: PlacedBlock) -> tuple[float, float]:
    assert block.position.z is not None
    half = block.extents_mm[2] / 2.0
    return block.position.z - half, block.position.z + half


def into_build_area(plan: AssemblyPlan) -> AssemblyPlan:
    """Centre the whole plan on the build area; drop what still sticks out."""
    resolved = resolve_heights(plan)
    if not resolved.blocks:
        return resolved
    bounds = unary_union([footprint(b) for b in resolved.blocks]).bounds
    cx, cy = (bounds[0] + bounds[2]) / 2.0, (bounds[1] + bounds[3]) / 2.0
    blocks = [moved(b, -cx, -cy) for b in resolved.blocks]
    limit = BUILD_AREA_HALF_MM
    kept = []
    for b in blocks:
        x0, y0, x1, y1 = footprint(b).bounds
        if min(x0, y0) >= -limit and max(x1, y1) <= limit:
            kept.append(b)
    return snap(resolved.model_copy(update={"blocks": kept}))


def bottom_up(plan: AssemblyPlan) -> AssemblyPlan:
    """Build order by height: what is below goes first (a stable sort keeps the rest)."""
    resolved = resolve_heights(plan)
    order = sorted(range(len(resolved.blocks)), key=lambda i: _z_range(resolved.blocks[i])[0])
    return snap(resolved.model_copy(update={"blocks": [resolved.blocks[i] for i in order]}))


def lower_top(plan: AssemblyPlan) -> AssemblyPlan:
    """Drop the highest block (the top of the tallest stack)."""
    resolved = resolve_heights(plan)
    if len(resolved.blocks) <= 1:
        return resolved
    highest = max(range(len(resolved.blocks)), key=lambda i: _z_range(resolved.blocks[i])[1])
    return drop(resolved, [highest])


# --- substitution ---------------------------------------------------------------------------


def orientations(t: BlockType) -> list[Part]:
    """A type's orientations: upright ones first (no re-orientation), then laid down."""
    x, y, z = t.extents_mm
    if t.shape is Shape.CYLINDER:
        return [Part(t, (x, y, z))]
    seen: list[Part] = []
    for dims in ((x, y, z), (y, x, z), (x, z, y), (z, x, y), (y, z, x), (z, y, x)):
        if not any(p.dims == dims for p in seen):
            seen.append(Part(t, dims))
    return seen


def closest_part(block: PlacedBlock, blockset: BlockSet, free: Counter[str]) -> Part | None:
    """The free block type and orientation nearest in size to what a plan block asked for."""
    want = block.extents_mm
    best: tuple[float, Part] | None = None
    for t in blockset.types:
        if free[t.key] <= 0:
            continue
        for part in orientations(t):
            cost = sum(abs(a - b) for a, b in zip(part.dims, want, strict=True))
            cost += SHAPE_PENALTY_MM if t.shape is not block.shape else 0.0
            cost += REORIENT_PENALTY_MM if part.reoriented else 0.0
            if best is None or cost < best[0]:
                best = (cost, part)
    return best[1] if best else None


def substitute_missing(plan: AssemblyPlan, blockset: BlockSet) -> AssemblyPlan:
    """Each missing block becomes the nearest free type, or is dropped when none is free."""
    resolved = resolve_heights(plan)
    allocation = allocate(resolved, blockset)
    free = free_counts(resolved, blockset)
    blocks: list[PlacedBlock] = []
    for block, alloc in zip(resolved.blocks, allocation.blocks, strict=True):
        if not alloc.missing:
            blocks.append(block)
            continue
        part = closest_part(block, blockset, free)
        if part is None:
            continue
        free[part.type.key] -= 1
        blocks.append(
            make_block(
                part, block.position.x, block.position.y, None, block.yaw, block.name, block.color
            )
        )
    return snap(resolved.model_copy(update={"blocks": blocks}))


def drop_missing(plan: AssemblyPlan, blockset: BlockSet) -> AssemblyPlan:
    allocation = allocate(resolve_heights(plan), blockset)
    return drop(plan, [b.index for b in allocation.blocks if b.missing])
