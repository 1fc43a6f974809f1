"""Plan geometry: footprints, supports, and what is wrong with each block before physics.

All in the plan frame (mm). A block's footprint is its bottom face seen from above (a
rotated rectangle or a disc); it rests on the ground or on blocks whose top meets its
bottom within ``CONTACT_TOL_MM`` and whose footprint overlaps its own.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

from shapely import STRtree, affinity
from shapely.geometry import Point, Polygon, box
from shapely.ops import unary_union

from idfra.blocks import Shape
from idfra.config import (
    BUILD_AREA_HALF_MM,
    COM_MARGIN_MM,
    CONTACT_TOL_MM,
    DISC_SEGMENTS,
    FLOATING_GAP_MM,
    FOOTPRINT_CACHE_SIZE,
    MAX_BUILD_HEIGHT_MM,
    MIN_CONTACT_AREA_MM2,
    OVERHANG_FRACTION,
    OVERLAP_TOL_MM,
)
from idfra.plan import AssemblyPlan, PlacedBlock

GROUND = "ground"

FLOATING = "floating"
OVERLAP = "overlap"
OUT_OF_WORKSPACE = "out_of_workspace"
OVERHANG = "overhang"
COM_OUTSIDE_SUPPORT = "com_outside_support"


def footprint(block: PlacedBlock) -> Polygon:
    """The block's bottom face projected on the table (mm)."""
    ex, ey, _ = block.extents_mm
    return _footprint(block.shape, ex, ey, block.position.x, block.position.y, block.yaw)


@functools.lru_cache(maxsize=FOOTPRINT_CACHE_SIZE)
def _footprint(shape: Shape, ex: float, ey: float, x: float, y: float, yaw: float) -> Polygon:
    """A footprint, made once per shape, size and pose (a check asks for each several times:
    geometry, reach, statics); shapely's geometries are immutable, so it is shared."""
    if shape is Shape.CYLINDER:
        return Point(x, y).buffer(ex / 2.0, quad_segs=DISC_SEGMENTS // 4)
    rect = box(x - ex / 2.0, y - ey / 2.0, x + ex / 2.0, y + ey / 2.0)
    if yaw == 0.0:
        return rect  # what a turn by 0 gives, vertex for vertex
    return affinity.rotate(rect, yaw, origin=(x, y), use_radians=False)


def resolve_heights(plan: AssemblyPlan) -> AssemblyPlan:
    """Fill every missing z so the block rests on the ground or the earlier blocks below it.

    The initial design gives only x, y and yaw (paper §III-A); the build order is the plan
    order, so a block can only rest on blocks placed before it.
    """
    if all(b.position.z is not None for b in plan.blocks):
        return plan
    resolved: list[PlacedBlock] = []
    prints: list[Polygon] = []
    tops: list[float] = []
    for block in plan.blocks:
        shape = footprint(block)
        if block.position.z is None:
            surface = 0.0
            for other, top in zip(prints, tops, strict=True):
                if top > surface and shape.intersection(other).area > MIN_CONTACT_AREA_MM2:
                    surface = top
            block = block.with_z(surface + block.extents_mm[2] / 2.0)
        assert block.position.z is not None
        resolved.append(block)
        prints.append(shape)
        tops.append(block.position.z + block.extents_mm[2] / 2.0)
    return plan.model_copy(update={"blocks": resolved})


@dataclass
class BlockGeometry:
    """What geometry says about one block of a plan (with every z resolved)."""

    index: int
    supports: list[int | str] = field(default_factory=list)
    errors: list[str] = field(default_factory=list)
    warnings: list[str] = field(default_factory=list)
    details: list[str] = field(default_factory=list)

    def flag(self, bucket: list[str], code: str, detail: str) -> None:
        if code not in bucket:
            bucket.append(code)
        self.details.append(f"{code}: {detail}")


def _penetration_depth(a: Polygon, b: Polygon) -> float:
    """Horizontal interpenetration of two convex footprints (narrow width of the overlap)."""
    overlap = a.intersection(b)
    if overlap.is_empty or overlap.area <= 0:
        return 0.0
    rect = overlap.minimum_rotated_rectangle
    if rect.geom_type != "Polygon":
        return 0.0
    xs, ys = rect.exterior.coords.xy
    sides = [math.dist((xs[i], ys[i]), (xs[i + 1], ys[i + 1])) for i in range(2)]
    return min(sides)


@functools.lru_cache(maxsize=1)
def _workspace() -> Polygon:
    """The reachable build area (a hair larger: a block flush with its edge is inside)."""
    area: Polygon = box(
        -BUILD_AREA_HALF_MM, -BUILD_AREA_HALF_MM, BUILD_AREA_HALF_MM, BUILD_AREA_HALF_MM
    ).buffer(1e-6)
    return area


def analyse(plan: AssemblyPlan) -> list[BlockGeometry]:
    """Supports, errors and warnings for every block (plan z must be resolved)."""
    blocks = plan.blocks
    prints = [footprint(b) for b in blocks]
    bottoms = [b.position.z - b.extents_mm[2] / 2.0 for b in blocks]  # type: ignore[operator]
    tops = [b.position.z + b.extents_mm[2] / 2.0 for b in blocks]  # type: ignore[operator]
    tree = STRtree(prints)
    workspace = _workspace()
    reports = [BlockGeometry(index=i) for i in range(len(blocks))]

    for i, report in enumerate(reports):
        neighbours = [int(j) for j in tree.query(prints[i]) if int(j) != i]
        contact_areas = {j: prints[i].intersection(prints[j]).area for j in neighbours}
        touching = [j for j in neighbours if contact_areas[j] > MIN_CONTACT_AREA_MM2]

        # supports: ground, or blocks whose top meets this bottom over a real area
        support_prints: list[Polygon] = []
        if abs(bottoms[i]) <= CONTACT_TOL_MM:
            report.supports.append(GROUND)
            support_prints.append(prints[i])
        for j in touching:
            if abs(tops[j] - bottoms[i]) <= CONTACT_TOL_MM:
                report.supports.append(j)
                support_prints.append(prints[i].intersection(prints[j]))

        # floating: the highest surface below the bottom is too far down
        surface = 0.0
        for j in touching:
            if tops[j] <= bottoms[i] + OVERLAP_TOL_MM:
                surface = max(surface, tops[j])
        gap = bottoms[i] - surface
        if gap > FLOATING_GAP_MM and not report.supports:
            report.flag(report.errors, FLOATING, f"bottom {gap:.1f} mm above the surface below")

        # overlap: with the table, or with another block
        if bottoms[i] < -OVERLAP_TOL_MM:
            report.flag(report.errors, OVERLAP, f"bottom {-bottoms[i]:.1f} mm into the table")
        for j in touching:
            vertical = min(tops[i], tops[j]) - max(bottoms[i], bottoms[j])
            if vertical <= OVERLAP_TOL_MM:
                continue
            depth = min(vertical, _penetration_depth(prints[i], prints[j]))
            if depth > OVERLAP_TOL_MM:
                report.flag(report.errors, OVERLAP, f"interpenetrates block {j} by {depth:.1f} mm")

        if not workspace.contains(prints[i]) or tops[i] > MAX_BUILD_HEIGHT_MM:
            report.flag(
                report.errors,
                OUT_OF_WORKSPACE,
                f"outside the build area (|x|, |y| <= {BUILD_AREA_HALF_MM:g} mm, "
                f"top <= {MAX_BUILD_HEIGHT_MM:g} mm)",
            )

        if not support_prints or GROUND in report.supports:
            continue
        # overhang: bottom face beyond the hull of its supports (a deck between piers is not)
        region = unary_union(support_prints)
        uncovered = prints[i].difference(region.convex_hull).area
        if uncovered > OVERHANG_FRACTION * prints[i].area:
            report.flag(
                report.warnings,
                OVERHANG,
                f"{100 * uncovered / prints[i].area:.0f}% of the bottom face is beyond "
                "its supports",
            )
        centre = Point(blocks[i].position.x, blocks[i].position.y)
        if region.convex_hull.distance(centre) > COM_MARGIN_MM:
            report.flag(
                report.warnings,
                COM_OUTSIDE_SUPPORT,
                f"centre of mass {region.convex_hull.distance(centre):.1f} mm outside its support",
            )
    return reports
