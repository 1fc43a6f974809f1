"""How far a plan is from losing equilibrium: its tilt margin and each block's placement margin.

Both are rigid-block statics (``idfra.statics``: compressive contact forces in linearised
friction cones), solved with HiGHS as block-diagonal LPs, one sub-problem per direction (and
per block), so that a whole margin costs a bounded handful of solves:

- **Tilt margin** (the tilting-table measure of rigid-block analysis): the table is tilted
  by θ so that every block feels, besides its weight, a horizontal load λ = tan θ times its
  weight in a direction d. Per direction an LP maximises λ; the margin is the smallest
  over ``TILT_DIRECTIONS`` directions, in degrees. A structure that is not in equilibrium
  gets the smallest tilt that would hold it, negated (``NO_EQUILIBRIUM_TILT_DEG`` if none
  can): zero or negative means no equilibrium on a level table.
- **Placement margin**: how far one block alone can be displaced horizontally, in any of
  ``PLACEMENT_DIRECTIONS`` directions, before the structure built up to it (it and the
  blocks before it) has no equilibrium: bisection to ``PLACEMENT_MARGIN_RESOLUTION_MM``
  up to ``PLACEMENT_MARGIN_CAP_MM``, all blocks and directions in one LP per probe. A
  displacement into a neighbour is blocked by it (the block would rest against it), so it
  counts as standing; the search assumes that a block that stands at some displacement in a
  direction stands at every smaller one. A block that rests on the table alone and touches
  no earlier block can go anywhere on the table: its margin is the cap, with no LP.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace

import numpy as np
from scipy.sparse import coo_matrix
from shapely import STRtree, affinity

from idfra.config import (
    CONTACT_TOL_MM,
    FRICTION_CONE_FACETS,
    MIN_CONTACT_AREA_MM2,
    NO_EQUILIBRIUM_TILT_DEG,
    PHYSICS,
    PLACEMENT_DIRECTIONS,
    PLACEMENT_MARGIN_CAP_MM,
    PLACEMENT_MARGIN_RESOLUTION_MM,
    SIDE_CONTACT_TOL_MM,
    STATICS_RESIDUAL_PENALTY,
    STATICS_RESIDUAL_TOL,
    TILT_DIRECTIONS,
    TILT_LOAD_FACTOR_CAP,
    TILT_STACK_COLUMNS,
    PhysicsParams,
)
from idfra.lp import minimise
from idfra.plan import AssemblyPlan
from idfra.statics import (
    Contact,
    PlanFrames,
    RigidBlock,
    cone_edges,
    equation_scale,
    frame_contacts,
    ground_contact,
    pair_contacts,
    plan_frames,
    wrench_triplets,
)


@dataclass(frozen=True)
class TiltMargin:
    """The tilt margin of one structure and the direction it is worst in."""

    degrees: float  # > 0: the least tilt that breaks it; <= 0: not in equilibrium when level
    direction_deg: float | None  # from +x towards +y; None when no tilt holds it


@dataclass(frozen=True)
class PlacementMargin:
    """How far one block alone can be misplaced before the structure up to it falls."""

    mm: float  # 0 when the structure up to it has no equilibrium as planned
    direction_deg: float | None  # the worst direction; None when no direction fails


def directions_deg(count: int) -> np.ndarray:
    """``count`` horizontal directions, evenly spaced from +x (degrees)."""
    return 360.0 * np.arange(count) / count


def _unit(angles_deg: np.ndarray) -> np.ndarray:
    radians = np.radians(angles_deg)
    return np.column_stack([np.cos(radians), np.sin(radians)])


@dataclass(frozen=True)
class Equations:
    """One structure's equilibrium equations in coordinate form, each block's six rows
    scaled by its weight (moments by weight × size): ``A f = 1`` on every vertical force
    row, 0 elsewhere, with ``f`` >= 0 the friction-cone edge forces (N)."""

    rows: np.ndarray
    cols: np.ndarray
    vals: np.ndarray
    shape: tuple[int, int]

    @property
    def height(self) -> int:
        return self.shape[0]

    @property
    def width(self) -> int:
        return self.shape[1]

    def columns(self, keep: np.ndarray, rows: int) -> Equations:
        """The columns where ``keep`` is true, and the first ``rows`` rows (a prefix)."""
        index = np.full(self.width, -1)
        index[keep] = np.arange(int(keep.sum()))
        inside = keep[self.cols] & (self.rows < rows)
        return Equations(
            self.rows[inside], index[self.cols[inside]], self.vals[inside], (rows, int(keep.sum()))
        )

    def beside(self, other: Equations) -> Equations:
        """These columns, then ``other``'s (same rows)."""
        return Equations(
            np.concatenate([self.rows, other.rows]),
            np.concatenate([self.cols, other.cols + self.width]),
            np.concatenate([self.vals, other.vals]),
            (self.height, self.width + other.width),
        )


def equations(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    *,
    facets: int = FRICTION_CONE_FACETS,
    gravity: float = PHYSICS.gravity,
) -> tuple[Equations, np.ndarray]:
    """The scaled equations of ``blocks`` held at ``contacts``, and each column's contact."""
    triplets = wrench_triplets(blocks, contacts, lambda c: cone_edges(c.normal, c.friction, facets))
    scale = equation_scale(blocks) * abs(gravity)
    scaled = triplets.vals / scale[triplets.rows]
    return Equations(triplets.rows, triplets.cols, scaled, triplets.shape), triplets.owner


class _StackedLP:
    """Independent sub-problems side by side (block-diagonal), solved as one LP; each
    sub-problem's columns are its equations' forces, then its extra columns."""

    def __init__(self) -> None:
        self.rows: list[np.ndarray] = []
        self.cols: list[np.ndarray] = []
        self.vals: list[np.ndarray] = []
        self.cost: list[np.ndarray] = []
        self.bounds: list[np.ndarray] = []
        self.height = 0
        self.width = 0
        self.extras: list[int] = []  # per sub-problem: the column of its first extra

    def add(
        self,
        system: Equations,
        extra: Sequence[np.ndarray],
        extra_cost: Sequence[float],
        extra_bounds: Sequence[tuple[float, float]],
    ) -> None:
        """Append one sub-problem: ``system`` plus one column per ``extra`` (a dense column
        of the sub-problem's rows), with its cost and bounds; forces cost nothing."""
        self.rows.append(system.rows + self.height)
        self.cols.append(system.cols + self.width)
        self.vals.append(system.vals)
        first = self.width + system.width
        for k, column in enumerate(extra):
            nonzero = np.flatnonzero(column)
            self.rows.append(nonzero + self.height)
            self.cols.append(np.full(len(nonzero), first + k))
            self.vals.append(column[nonzero])
        self.cost.append(np.concatenate([np.zeros(system.width), extra_cost]))
        force_bounds = np.column_stack([np.zeros(system.width), np.full(system.width, np.inf)])
        self.bounds.append(np.vstack([force_bounds, np.asarray(extra_bounds, dtype=float)]))
        self.extras.append(first)
        self.height += system.height
        self.width = first + len(extra)

    def solve(self) -> np.ndarray:
        """The optimal columns (all sub-problems' equations = 0)."""
        a_eq = coo_matrix(
            (np.concatenate(self.vals), (np.concatenate(self.rows), np.concatenate(self.cols))),
            shape=(self.height, self.width),
        ).tocsc()
        bounds = np.vstack(self.bounds)
        return minimise(
            np.concatenate(self.cost),
            a_eq,
            np.zeros(self.height),
            bounds[:, 0],
            bounds[:, 1],
            what="stability-margin",
        )


def _weight_column(height: int) -> np.ndarray:
    """The load column: -1 on every vertical force row (its factor α scales all weights)."""
    column = np.zeros(height)
    column[2::6] = -1.0
    return column


def _horizontal_column(height: int, direction: np.ndarray) -> np.ndarray:
    column = np.zeros(height)
    column[0::6] = direction[0]
    column[1::6] = direction[1]
    return column


def tilt_margin(
    system: Equations, standing: bool, *, directions: int = TILT_DIRECTIONS
) -> TiltMargin:
    """The tilt margin of one structure from its scaled equations.

    Per direction d the columns are the forces, λ' (horizontal load, × weight) and α (the
    weights' factor): ``A f + λ' h_d − α w = 0``. The cone is homogeneous, so α is 1 where
    any load can be held and 0 where none can, and λ = λ'/α. Standing: maximise λ' (α too);
    not standing: the least λ' that holds it, α first.
    """
    angles = directions_deg(directions)
    weight = _weight_column(system.height)
    sense = -1.0 if standing else 1.0
    per_stack = max(1, TILT_STACK_COLUMNS // max(1, system.width))
    loads, weights = [], []
    for start in range(0, len(angles), per_stack):
        lp = _StackedLP()
        for direction in _unit(angles[start : start + per_stack]):
            lp.add(
                system,
                [_horizontal_column(system.height, direction), weight],
                [sense, -STATICS_RESIDUAL_PENALTY],
                [(0.0, TILT_LOAD_FACTOR_CAP), (0.0, 1.0)],
            )
        x = lp.solve()
        first = np.asarray(lp.extras)
        loads.append(x[first])
        weights.append(x[first + 1])
    alpha = np.concatenate(weights)
    load = np.concatenate(loads)
    held = alpha >= 1.0 - STATICS_RESIDUAL_TOL
    factors = np.where(held, load / np.maximum(alpha, STATICS_RESIDUAL_TOL), 0.0)
    if standing:
        worst = int(np.argmin(factors))
        return TiltMargin(math.degrees(math.atan(factors[worst])), float(angles[worst]))
    if not held.any():
        return TiltMargin(NO_EQUILIBRIUM_TILT_DEG, None)
    best = int(np.argmin(np.where(held, factors, np.inf)))
    # 0.0 stays 0.0 (never -0.0): a structure that any tilt at all restores
    return TiltMargin(0.0 - math.degrees(math.atan(factors[best])), float(angles[best]))


def _prefix_columns(contacts: Sequence[Contact], owner: np.ndarray) -> np.ndarray:
    """Per column: the number of blocks a prefix needs to hold that column's contact."""
    needs = np.array([max(c.body, c.other) + 1 for c in contacts], dtype=int)
    return needs[owner] if len(owner) else owner


def tilt_margins(
    plan: AssemblyPlan,
    standing: Sequence[bool],
    *,
    params: PhysicsParams = PHYSICS,
    facets: int = FRICTION_CONE_FACETS,
    directions: int = TILT_DIRECTIONS,
) -> list[TiltMargin]:
    """The tilt margin of every prefix of the build order (entry k: blocks 0..k).

    Args:
        plan: heights resolved.
        standing: per prefix, whether it is in equilibrium (``prefix_equilibria``).
    """
    frames = plan_frames(plan, params)
    contacts = frame_contacts(frames)
    system, owner = equations(frames.blocks, contacts, facets=facets, gravity=params.gravity)
    needs = _prefix_columns(contacts, owner)
    return [
        tilt_margin(system.columns(needs <= k, 6 * k), standing[k - 1], directions=directions)
        for k in range(1, len(frames.blocks) + 1)
    ]


def _displaced(frames: PlanFrames, i: int, shift_mm: np.ndarray) -> PlanFrames:
    """The frames with block ``i`` moved horizontally by ``shift_mm``."""
    prints = list(frames.prints)
    prints[i] = affinity.translate(prints[i], xoff=shift_mm[0], yoff=shift_mm[1])
    centres = frames.centres.copy()
    centres[i] = centres[i] + shift_mm
    blocks = list(frames.blocks)
    com = blocks[i].com_m + np.array([shift_mm[0], shift_mm[1], 0.0]) / 1000.0
    blocks[i] = replace(blocks[i], com_m=com)
    return replace(frames, prints=prints, centres=centres, blocks=blocks)


class _PlacementProbe:
    """The structure up to block ``i`` with block ``i`` displaced: its scaled equations, or
    None when the displacement pushes the block into an earlier one (blocked: it stands)."""

    def __init__(self, frames: PlanFrames, facets: int, gravity: float) -> None:
        self.frames = frames
        self.facets = facets
        self.gravity = gravity
        self.tree = STRtree([p.buffer(SIDE_CONTACT_TOL_MM) for p in frames.prints])
        contacts = frame_contacts(frames)
        system, owner = equations(frames.blocks, contacts, facets=facets, gravity=gravity)
        needs = _prefix_columns(contacts, owner)
        # the blocks before ``i`` hold each other as planned, whatever ``i`` does
        self.earlier = [system.columns(needs <= i, 6 * (i + 1)) for i in range(len(frames.blocks))]

    def free_standing(self, i: int) -> bool:
        """Block ``i`` rests on the table and touches no earlier block."""
        if ground_contact(self.frames, i) is None:
            return False
        reach = self.frames.prints[i].buffer(SIDE_CONTACT_TOL_MM)
        return not any(
            pair_contacts(self.frames, i, int(j)) for j in self.tree.query(reach) if int(j) < i
        )

    def equations(self, i: int, shift_mm: np.ndarray) -> Equations | None:
        moved = _displaced(self.frames, i, shift_mm)
        reach = moved.prints[i].buffer(SIDE_CONTACT_TOL_MM)
        near = sorted(int(j) for j in self.tree.query(reach) if int(j) < i)
        for j in near:
            vertical = min(moved.tops[i], moved.tops[j]) - max(moved.bottoms[i], moved.bottoms[j])
            overlap = moved.prints[i].intersection(moved.prints[j]).area
            if vertical > CONTACT_TOL_MM and overlap > MIN_CONTACT_AREA_MM2:
                return None
        contacts = [c for c in [ground_contact(moved, i)] if c is not None]
        for j in near:
            contacts.extend(pair_contacts(moved, i, j))
        own, _ = equations(
            moved.blocks[: i + 1], contacts, facets=self.facets, gravity=self.gravity
        )
        return self.earlier[i].beside(own)


def _stand(systems: list[Equations]) -> np.ndarray:
    """Per system: can it hold its weights? One LP for all: each maximises the weights'
    factor α in [0, 1] (homogeneous cones: α is 1 where equilibrium exists, else 0)."""
    if not systems:
        return np.zeros(0, dtype=bool)
    lp = _StackedLP()
    for system in systems:
        lp.add(system, [_weight_column(system.height)], [-1.0], [(0.0, 1.0)])
    x = lp.solve()
    return np.asarray(x[np.asarray(lp.extras)] >= 1.0 - STATICS_RESIDUAL_TOL)


def placement_margins(
    plan: AssemblyPlan,
    standing: Sequence[bool],
    *,
    params: PhysicsParams = PHYSICS,
    facets: int = FRICTION_CONE_FACETS,
    directions: int = PLACEMENT_DIRECTIONS,
    cap_mm: float = PLACEMENT_MARGIN_CAP_MM,
    resolution_mm: float = PLACEMENT_MARGIN_RESOLUTION_MM,
) -> list[PlacementMargin]:
    """Every block's placement margin (plan heights resolved; ``standing``: per prefix).

    Per block the bracket [low, high] holds the smallest failing displacement over the
    directions that fail at ``high``: one LP probes every direction at the cap, then one per
    halving probes the midpoint in the directions still failing at ``high`` (a direction
    that stands at the midpoint cannot fail first once ``high`` comes down to it), until the
    bracket is within ``resolution_mm``. All blocks share each LP.
    """
    frames = plan_frames(plan, params)
    probe = _PlacementProbe(frames, facets, params.gravity)
    angles = directions_deg(directions)
    units = _unit(angles)
    active = [i for i in range(len(frames.blocks)) if standing[i] and not probe.free_standing(i)]
    low = dict.fromkeys(active, 0.0)
    high = dict.fromkeys(active, cap_mm)
    failing = {i: list(range(directions)) for i in active}

    def fails_at(distance: dict[int, float]) -> dict[int, list[int]]:
        asked: list[tuple[int, int]] = []
        systems: list[Equations] = []
        for i, ds in failing.items():
            for d in ds:
                system = probe.equations(i, distance[i] * units[d])
                if system is not None:  # None: blocked by a neighbour, so it stands
                    asked.append((i, d))
                    systems.append(system)
        found: dict[int, list[int]] = {i: [] for i in failing}
        for (i, d), stands in zip(asked, _stand(systems), strict=True):
            if not stands:
                found[i].append(d)
        return found

    failing = {i: ds for i, ds in fails_at(high).items() if ds}
    halvings = math.ceil(math.log2(cap_mm / resolution_mm) - 1e-9)
    for _ in range(halvings):
        if not failing:
            break
        middle = {i: (low[i] + high[i]) / 2.0 for i in failing}
        for i, ds in fails_at(middle).items():
            if ds:
                high[i], failing[i] = middle[i], ds
            else:
                low[i] = middle[i]
    margins = []
    for i in range(len(frames.blocks)):
        if not standing[i]:
            margins.append(PlacementMargin(0.0, None))
        elif i not in failing:  # free-standing, or no direction fails up to the cap
            margins.append(PlacementMargin(cap_mm, None))
        else:
            steps = math.floor(low[i] / resolution_mm + 1e-9)
            worst = float(angles[min(failing[i])])
            margins.append(PlacementMargin(round(steps * resolution_mm, 6), worst))
    return margins
