"""Can the robot place each block straight down, in the planned order?

The cup comes down on a block's top face and lowers it vertically onto its target pose. What
moves down is the held block's footprint (from its target bottom upwards), the suction rod
above its top face, and the wrist above the flange. A block placed earlier that stands in one
of these columns is in the way (plan frame, mm): the held block would be driven into it.

``suggest_order`` looks for an order of the same blocks in which every block is reachable and
every prefix stands in static equilibrium (``statics``), keeping the planned order wherever it
can; the search is bounded by ``REACH_ORDER_MAX_SOLVES`` equilibrium solves.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field

from shapely.geometry import Point, Polygon

from idfra.config import (
    CONTACT_TOL_MM,
    DISC_BOX_SLACK_MM,
    MIN_CONTACT_AREA_MM2,
    REACH_ORDER_MAX_SOLVES,
    REACH_ROD_RADIUS_MM,
    REACH_WRIST_RADIUS_MM,
    SUCTION_TOOL_LENGTH_M,
)
from idfra.geometry import footprint, resolve_heights
from idfra.plan import AssemblyPlan
from idfra.statics import check_equilibrium

UNREACHABLE = "unreachable"


class _Column:
    """A vertical prism from ``bottom_mm`` upwards over ``area`` (a polygon, or the disc of a
    radius about a centre, built when first asked for: most columns have nothing beside
    them that their bounding box meets); with ``whole``, only a block wholly above its
    bottom counts (one that reaches in from below overlaps the held block itself)."""

    def __init__(
        self,
        area: Polygon | tuple[float, float, float],
        bottom_mm: float,
        whole: bool = False,
    ) -> None:
        """Args:
        area: the column's cross-section, or (x, y, radius) of a disc.
        """
        self.bottom_mm = bottom_mm
        self.whole = whole
        self._area = area
        if isinstance(area, Polygon):
            self.bounds: tuple[float, ...] = area.bounds
        else:  # a disc's box, by a hair too large: a box test can only let more through
            x, y, r = area
            r += DISC_BOX_SLACK_MM
            self.bounds = (x - r, y - r, x + r, y + r)

    @property
    def area(self) -> Polygon:
        if not isinstance(self._area, Polygon):
            x, y, radius = self._area
            self._area = Point(x, y).buffer(radius)
        return self._area


@dataclass
class Reachability:
    """Which earlier blocks stand in each block's way down, and an order that avoids them."""

    blocked_by: dict[int, list[int]] = field(default_factory=dict)  # index -> earlier blocks
    suggested_order: list[int] | None = None
    searched: bool = False  # an order was looked for (some block is unreachable)

    @property
    def unreachable(self) -> list[int]:
        return sorted(self.blocked_by)


def _bounds(plan: AssemblyPlan) -> tuple[list[Polygon], list[float], list[float]]:
    prints = [footprint(b) for b in plan.blocks]
    bottoms = [float(b.position.z or 0.0) - b.extents_mm[2] / 2.0 for b in plan.blocks]
    tops = [float(b.position.z or 0.0) + b.extents_mm[2] / 2.0 for b in plan.blocks]
    return prints, bottoms, tops


def _columns(plan: AssemblyPlan, i: int, prints: list[Polygon], tops: list[float]) -> list[_Column]:
    """What sweeps down to place block ``i``: the block above its top, the rod, the wrist."""
    block = plan.blocks[i]
    x, y = block.position.x, block.position.y
    flange = tops[i] + SUCTION_TOOL_LENGTH_M * 1000.0
    return [
        _Column(prints[i], tops[i] - CONTACT_TOL_MM, whole=True),
        _Column((x, y, REACH_ROD_RADIUS_MM), tops[i]),
        _Column((x, y, REACH_WRIST_RADIUS_MM), flange),
    ]


def obstructions(plan: AssemblyPlan) -> dict[int, set[int]]:
    """For each block, every other block that would be in its way if placed before it."""
    prints, bottoms, tops = _bounds(plan)
    columns = [_columns(plan, i, prints, tops) for i in range(len(plan.blocks))]
    boxes = [p.bounds for p in prints]
    out: dict[int, set[int]] = {i: set() for i in range(len(plan.blocks))}
    for i, cols in enumerate(columns):
        col_boxes = [col.bounds for col in cols]
        for j in range(len(plan.blocks)):
            if j == i:
                continue
            for col, col_box in zip(cols, col_boxes, strict=True):
                # j reaches into the column (above its bottom) over a real area
                if tops[j] <= col.bottom_mm + CONTACT_TOL_MM:
                    continue
                if col.whole and bottoms[j] < col.bottom_mm:
                    continue
                if _apart(col_box, boxes[j]):
                    continue  # no common area
                if col.area.intersection(prints[j]).area > MIN_CONTACT_AREA_MM2:
                    out[i].add(j)
                    break
    return out


def _apart(a: tuple[float, ...], b: tuple[float, ...]) -> bool:
    """Bounding boxes (min x, min y, max x, max y) with no area in common."""
    return a[2] <= b[0] or b[2] <= a[0] or a[3] <= b[1] or b[3] <= a[1]


def _stands(plan: AssemblyPlan, members: frozenset[int]) -> bool:
    sub = plan.model_copy(update={"blocks": [plan.blocks[k] for k in sorted(members)]})
    return check_equilibrium(sub).equilibrium


def suggest_order(
    plan: AssemblyPlan,
    blockers: dict[int, set[int]],
    *,
    max_solves: int = REACH_ORDER_MAX_SOLVES,
    known: Mapping[frozenset[int], bool] | None = None,
) -> list[int] | None:
    """An order of every block, each reachable and every prefix in equilibrium, or None.

    Depth first, the planned order preferred at every step; a set of placed blocks is solved
    once (equilibrium does not depend on the order within it); at most ``max_solves`` solves.

    Args:
        known: sets of blocks whose equilibrium the caller already has (the plan's prefixes):
            taken instead of solved, each counted against ``max_solves`` as a solve, so the
            search and its answer are those without them.
    """
    given = known or {}
    n = len(plan.blocks)
    # a block must come before every block that would stand in its way
    before: dict[int, set[int]] = {k: set() for k in range(n)}
    for i, ways in blockers.items():
        for j in ways:
            before[j].add(i)
    memo: dict[frozenset[int], bool] = {}
    budget = [max_solves]

    def stands(members: frozenset[int]) -> bool | None:
        if members not in memo:
            if budget[0] <= 0:
                return None
            budget[0] -= 1
            found = given.get(members)
            memo[members] = _stands(plan, members) if found is None else found
        return memo[members]

    def extend(order: list[int], placed: frozenset[int]) -> list[int] | None:
        if len(order) == n:
            return order
        for k in range(n):
            if k in placed or not before[k] <= placed:
                continue
            if blockers[k] & placed:
                continue
            ok = stands(placed | {k})
            if ok is None:
                return None
            if ok:
                found = extend([*order, k], placed | {k})
                if found is not None:
                    return found
                if budget[0] <= 0:
                    return None
        return None

    return extend([], frozenset())


def reachability(
    plan: AssemblyPlan,
    *,
    suggest: bool = True,
    prefix_standing: Sequence[bool] | None = None,
) -> Reachability:
    """The blocks that cannot be placed straight down in plan order (z resolved), and an order
    of the same blocks that is reachable and stands at every step, when ``suggest``.

    Args:
        prefix_standing: per prefix of the build order (entry k: blocks 0..k), in
            equilibrium or not, when the caller solved them: the search takes these.
    """
    blockers = obstructions(plan)
    result = Reachability()
    for i, ways in blockers.items():
        earlier = sorted(j for j in ways if j < i)
        if earlier:
            result.blocked_by[i] = earlier
    if result.blocked_by and suggest:
        result.searched = True
        known = {frozenset(range(k + 1)): stands for k, stands in enumerate(prefix_standing or [])}
        result.suggested_order = suggest_order(plan, blockers, known=known)
    return result


def reorder(plan: AssemblyPlan, order: list[int]) -> AssemblyPlan:
    """The plan with its blocks in ``order`` (a permutation of its indices)."""
    if sorted(order) != list(range(len(plan.blocks))):
        raise ValueError(f"order {order} is not a permutation of the plan's blocks")
    return plan.model_copy(update={"blocks": [plan.blocks[k] for k in order]})


def unreachable_detail(plan: AssemblyPlan, i: int, reach: Reachability) -> str:
    """What is in block ``i``'s way, and the fix."""
    names = [
        f"{j} ({plan.blocks[j].name})" if plan.blocks[j].name else str(j)
        for j in range(len(plan.blocks))
    ]
    ways = ", ".join(names[j] for j in reach.blocked_by[i])
    text = (
        f"block {names[i]} cannot be lowered straight onto its target: block(s) {ways}, "
        "placed earlier, stand in the column of the held block, the cup or the wrist"
    )
    if reach.suggested_order is not None:
        order = ", ".join(str(k) for k in reach.suggested_order)
        return text + f"; fix: build in the order {order} (reachable and stable at every step)"
    return text + (
        f"; fix: place block {i} before block(s) "
        + ", ".join(str(j) for j in reach.blocked_by[i])
        + ", or move it out of their column (no order of these blocks that is both reachable "
        "and stable at every step was found)"
    )


def order_for_reach(plan: AssemblyPlan) -> tuple[AssemblyPlan, list[int] | None]:
    """The plan in a reachable order that stands at every step, and that order (indices into
    ``plan``); the plan unchanged and None when it is reachable already or no order is found.
    Heights are resolved first, in the given order."""
    resolved = resolve_heights(plan)
    reach = reachability(resolved)
    if reach.suggested_order is None:
        return plan, None
    return reorder(resolved, reach.suggested_order), reach.suggested_order
