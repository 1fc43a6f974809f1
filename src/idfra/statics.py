"""Rigid-block static equilibrium: do contact forces exist that hold every block still?

The model (the classic rigid-block one, solved as a linear program):

- Blocks are rigid, of uniform density (``PhysicsParams.density_kg_m3``), loaded by gravity.
- Contacts come from the geometry: a block's bottom face on the ground or on the top face of
  a block below (contact polygon = the intersection of the two footprints, DESIGN §3), and
  side faces that touch (a vertical rectangle: the shared edge times the shared height).
- At every vertex of a contact polygon acts one force, compressive only (no glue), inside a
  Coulomb cone with μ = μ_a·μ_b, the product of the two bodies' lateral frictions as
  PyBullet combines them (0.5 per block: 0.25 block–block and block–ground). The cone is
  linearised by ``FRICTION_CONE_FACETS`` edges inscribed in it, so the LP never claims more
  friction than Coulomb allows (at worst ``cos(π/facets)`` of it).
- Equilibrium: for every block, the contact forces and its weight sum to zero force and
  zero moment about its centre of mass. The LP minimises the per-block residual (force
  residual over the block's weight, moment residual over weight times its size); the plan is
  in equilibrium iff every residual vanishes, and blocks with a residual are the ones that
  cannot be balanced.

A rigid model admits internal forces a real stack never builds up (statically indeterminate
squeezes); it says whether equilibrium *can* exist, not which forces the simulator will find.
"""

from __future__ import annotations

import functools
from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix, csc_matrix, diags, hstack, identity
from shapely import STRtree
from shapely.geometry import Polygon

from idfra.blocks import Shape, volume_m3
from idfra.config import (
    CONTACT_TOL_MM,
    FRICTION_CONE_FACETS,
    MIN_CONTACT_AREA_MM2,
    MIN_SIDE_CONTACT_MM,
    PHYSICS,
    SIDE_CONTACT_TOL_MM,
    STATICS_RESIDUAL_TOL,
    PhysicsParams,
)
from idfra.errors import SimulationError
from idfra.geometry import footprint
from idfra.lp import minimise
from idfra.plan import AssemblyPlan

GROUND_BODY = -1  # ``Contact.other`` for the table
DENSE_LP_ENTRIES = 400_000  # LPs up to this many matrix entries are passed dense
CONE_CACHE_SIZE = 256  # friction pyramids kept (one per distinct normal, friction, facets)


@dataclass(frozen=True)
class RigidBlock:
    """A block as the statics sees it: its mass, centre of mass (m) and size (m)."""

    mass_kg: float
    com_m: np.ndarray  # (3,)
    size_m: float  # a characteristic length: moment residuals are scaled by weight × size


@dataclass(frozen=True)
class Contact:
    """Where ``body`` is pushed by ``other`` (a block index, or ``GROUND_BODY``).

    The force at each point acts on ``body`` along ``normal`` (and its reaction on ``other``).
    """

    body: int
    other: int
    points_m: np.ndarray  # (k, 3)
    normal: np.ndarray  # (3,) unit, pointing into ``body``
    friction: float


@dataclass(frozen=True)
class EquilibriumResult:
    """Whether contact forces can hold every block; which blocks they cannot."""

    equilibrium: bool
    unbalanced: list[int]  # block indices, ascending (none for a prefix proven to tip)
    residuals: list[float]  # per block: normalised force + moment residual (LP only)


def _tangents(normal: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    helper = np.array([1.0, 0.0, 0.0]) if abs(normal[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(normal, helper)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(normal, t1)


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """``np.cross`` over the last axis (length 3), the same products, without its
    per-call axis handling (it costs more than the product on these small arrays)."""
    a0, a1, a2 = a[..., 0], a[..., 1], a[..., 2]
    b0, b1, b2 = b[..., 0], b[..., 1], b[..., 2]
    return np.stack([a1 * b2 - a2 * b1, a2 * b0 - a0 * b2, a0 * b1 - a1 * b0], axis=-1)


def cone_edges(normal: np.ndarray, friction: float, facets: int) -> np.ndarray:
    """Edges (facets, 3) of the pyramid inscribed in the friction cone about ``normal``
    (read-only: the same normal, friction and facets give the same array)."""
    key = np.asarray(normal, dtype=float)
    return _cone_edges(key.tobytes(), float(friction), int(facets))


@functools.lru_cache(maxsize=CONE_CACHE_SIZE)
def _cone_edges(normal_bytes: bytes, friction: float, facets: int) -> np.ndarray:
    """``cone_edges`` of a normal given by its bytes: a plan's contacts share a few normals
    (every bottom face is +z), so each pyramid is built once."""
    normal = np.frombuffer(normal_bytes, dtype=float)
    t1, t2 = _tangents(normal)
    angles = 2.0 * np.pi * np.arange(facets) / facets
    edges = normal + friction * (np.outer(np.cos(angles), t1) + np.outer(np.sin(angles), t2))
    edges.setflags(write=False)
    return edges


@dataclass(frozen=True)
class WrenchTriplets:
    """A wrench matrix in coordinate form: entry (rows[k], cols[k]) is vals[k]."""

    rows: np.ndarray
    cols: np.ndarray
    vals: np.ndarray
    owner: np.ndarray  # per column: the index of its contact
    shape: tuple[int, int]

    def matrix(self) -> csc_matrix:
        return coo_matrix((self.vals, (self.rows, self.cols)), shape=self.shape).tocsc()


def wrench_triplets(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    directions: Callable[[Contact], np.ndarray],
) -> WrenchTriplets:
    """Wrench per unit force along each of ``directions(contact)`` (d, 3) at every contact
    point, on every block: (6 n, columns) in block-major rows (force xyz, moment xyz), and
    each column's contact. Columns run point-major: point 0's directions, then point 1's."""
    n = len(blocks)
    empty = np.zeros(0, dtype=int)
    if not contacts:
        return WrenchTriplets(empty, empty, np.zeros(0), empty, (6 * n, 0))
    # one row per column: its point, its direction, its contact (point-major per contact)
    points: list[np.ndarray] = []
    forces: list[np.ndarray] = []
    owners: list[int] = []
    for contact in contacts:
        edges = directions(contact)  # (f, 3)
        k = len(contact.points_m)
        points.append(np.repeat(contact.points_m, len(edges), axis=0))
        forces.append(np.tile(edges, (k, 1)))
        owners.append(k * len(edges))
    point = np.concatenate(points)
    force = np.concatenate(forces)
    owner = np.repeat(np.arange(len(contacts)), owners)
    column = np.arange(len(point))
    bodies = np.array([c.body for c in contacts])[owner]
    others = np.array([c.other for c in contacts])[owner]
    coms = np.array([b.com_m for b in blocks]).reshape(-1, 3)
    rows: list[np.ndarray] = []
    cols: list[np.ndarray] = []
    vals: list[np.ndarray] = []
    for target, sign in ((bodies, 1.0), (others, -1.0)):
        on = np.flatnonzero(target != GROUND_BODY)  # the table takes no equations
        pushed = sign * force[on]
        wrench = np.concatenate([pushed, _cross(point[on] - coms[target[on]], pushed)], axis=1)
        rows.append((6 * target[on][:, None] + np.arange(6)).ravel())
        cols.append(np.repeat(column[on], 6))
        vals.append(wrench.ravel())
    return WrenchTriplets(
        rows=np.concatenate(rows),
        cols=np.concatenate(cols),
        vals=np.concatenate(vals),
        owner=owner,
        shape=(6 * n, len(point)),
    )


def point_wrenches(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    directions: Callable[[Contact], np.ndarray],
) -> tuple[csc_matrix, np.ndarray]:
    """``wrench_triplets`` as a sparse matrix, and each column's contact."""
    triplets = wrench_triplets(blocks, contacts, directions)
    return triplets.matrix(), triplets.owner


def _wrench_matrix(
    blocks: Sequence[RigidBlock], contacts: Sequence[Contact], facets: int
) -> tuple[csc_matrix, np.ndarray]:
    """Wrenches of every friction-cone edge at every contact point (``point_wrenches``)."""
    return point_wrenches(
        blocks, contacts, lambda contact: cone_edges(contact.normal, contact.friction, facets)
    )


def equation_scale(blocks: Sequence[RigidBlock]) -> np.ndarray:
    """Per equation row (6 per block): forces by the block's weight per unit gravity, moments
    by weight times size, so that every block's residual is relative to its own load."""
    masses = np.array([b.mass_kg for b in blocks])
    sizes = np.array([b.size_m for b in blocks])
    return np.column_stack(
        [np.repeat(masses[:, None], 3, 1), np.repeat((masses * sizes)[:, None], 3, 1)]
    ).ravel()


def gravity_load(blocks: Sequence[RigidBlock], gravity: float) -> np.ndarray:
    """The weights as block-major wrenches about each centre of mass: (0, 0, m g, 0, 0, 0)."""
    load = np.zeros(6 * len(blocks))
    load[6 * np.arange(len(blocks)) + 2] = np.array([b.mass_kg for b in blocks]) * gravity
    return load


def _least_residual(
    blocks: Sequence[RigidBlock], wrenches: csc_matrix, gravity: float
) -> EquilibriumResult:
    n = len(blocks)
    m = 6 * n
    scale = equation_scale(blocks) * abs(gravity)
    # contact forces must cancel gravity, (0, 0, m g) at each centre of mass
    load = gravity_load(blocks, gravity)
    columns = wrenches.shape[1]
    a_eq: np.ndarray | csc_matrix
    if m * (columns + 2 * m) <= DENSE_LP_ENTRIES:
        # small problems: one dense matrix is cheaper than sparse assembly
        eye = np.eye(m)
        a_eq = np.hstack([wrenches.toarray() / scale[:, None], eye, -eye])
    else:
        sparse_eye = identity(m, format="csc")
        a_eq = hstack([diags(1.0 / scale) @ wrenches, sparse_eye, -sparse_eye], format="csc")
    cost = np.concatenate([np.zeros(columns), np.ones(2 * m)])
    width = columns + 2 * m
    x = minimise(
        cost,
        csc_matrix(a_eq),
        -load / scale,
        np.zeros(width),
        np.full(width, np.inf),
        what="equilibrium",
    )
    slack = x[columns : columns + m] + x[columns + m :]
    residuals = slack.reshape(n, 6).sum(axis=1)
    unbalanced = [int(i) for i in np.flatnonzero(residuals > STATICS_RESIDUAL_TOL)]
    return EquilibriumResult(not unbalanced, unbalanced, [float(r) for r in residuals])


def solve_equilibrium(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    *,
    gravity: float = PHYSICS.gravity,
    facets: int = FRICTION_CONE_FACETS,
) -> EquilibriumResult:
    """The LP: non-negative cone-edge forces at every contact point, least residual.

    Args:
        blocks: the free bodies (indices into this list are the contacts' ``body``/``other``).
        contacts: where forces may act.
        gravity: vertical acceleration (m/s², negative is down).
        facets: edges of the linearised friction cone.
    """
    if not blocks:
        return EquilibriumResult(True, [], [])
    wrenches, _ = _wrench_matrix(blocks, contacts, facets)
    return _least_residual(blocks, wrenches, gravity)


def _block_frames(
    plan: AssemblyPlan, params: PhysicsParams
) -> tuple[list[RigidBlock], list[Polygon], np.ndarray, np.ndarray]:
    blocks = []
    prints = []
    bottoms = []
    tops = []
    for block in plan.blocks:
        if block.position.z is None:
            raise SimulationError(f"block {block.name!r} has no height: resolve heights first")
        ex, ey, ez = block.extents_mm
        shape = footprint(block)
        mass = params.density_kg_m3 * volume_m3(block.shape, (ex / 1e3, ey / 1e3, ez / 1e3))
        com = np.array([block.position.x, block.position.y, block.position.z]) / 1000.0
        blocks.append(RigidBlock(mass, com, max(ex, ey, ez) / 1000.0))
        prints.append(shape)
        bottoms.append(block.position.z - ez / 2.0)
        tops.append(block.position.z + ez / 2.0)
    return blocks, prints, np.asarray(bottoms), np.asarray(tops)


def _polygon_points(polygon: Polygon, z_mm: float) -> np.ndarray:
    coords = np.asarray(polygon.exterior.coords)[:-1]
    return np.column_stack([coords[:, 0], coords[:, 1], np.full(len(coords), z_mm)]) / 1000.0


def _side_contact(
    i: int,
    j: int,
    prints: list[Polygon],
    centres: np.ndarray,
    z_range: tuple[float, float],
    curved: bool,
    friction: float,
) -> Contact | None:
    """Side faces of ``i`` and ``j`` that touch: a vertical rectangle (a line if curved)."""
    region = (
        prints[i].buffer(SIDE_CONTACT_TOL_MM).intersection(prints[j].buffer(SIDE_CONTACT_TOL_MM))
    )
    if region.is_empty or region.area <= 0:
        return None
    rect = np.asarray(region.minimum_rotated_rectangle.exterior.coords)[:4]
    sides = [np.linalg.norm(rect[k + 1] - rect[k]) for k in range(2)]
    long_k = int(np.argmax(sides))
    if sides[long_k] < MIN_SIDE_CONTACT_MM:
        return None  # corners meeting: no face to push through
    short_k = 1 - long_k
    # the contact segment joins the midpoints of the rectangle's two short sides
    a = (rect[short_k] + rect[short_k + 1]) / 2.0
    b = (rect[(short_k + 2) % 4] + rect[(short_k + 3) % 4]) / 2.0
    direction = (b - a) / np.linalg.norm(b - a)
    normal = np.array([-direction[1], direction[0], 0.0])
    middle = (a + b) / 2.0
    if np.dot(normal[:2], centres[i] - middle) < 0:
        normal = -normal
    ends = [middle] if curved else [a, b]
    points = [np.array([e[0], e[1], z]) for e in ends for z in z_range]
    return Contact(i, j, np.asarray(points) / 1000.0, normal, friction)


@dataclass(frozen=True)
class PlanFrames:
    """What the contact search needs of every block of a plan (footprints and heights in mm)."""

    blocks: list[RigidBlock]
    prints: list[Polygon]
    bottoms: np.ndarray
    tops: np.ndarray
    centres: np.ndarray  # (n, 2) mm
    curved: list[bool]
    friction: float  # μ of every contact: the product of the two bodies' lateral frictions


def plan_frames(plan: AssemblyPlan, params: PhysicsParams = PHYSICS) -> PlanFrames:
    """The frames of a plan whose heights are resolved."""
    blocks, prints, bottoms, tops = _block_frames(plan, params)
    return PlanFrames(
        blocks=blocks,
        prints=prints,
        bottoms=bottoms,
        tops=tops,
        centres=np.array([[b.position.x, b.position.y] for b in plan.blocks]),
        curved=[b.shape is Shape.CYLINDER for b in plan.blocks],
        friction=params.lateral_friction * params.lateral_friction,
    )


def ground_contact(frames: PlanFrames, i: int) -> Contact | None:
    """Block ``i``'s bottom face on the table, if it rests there."""
    if abs(frames.bottoms[i]) > CONTACT_TOL_MM:
        return None
    points = _polygon_points(frames.prints[i], 0.0)
    return Contact(i, GROUND_BODY, points, np.array([0.0, 0.0, 1.0]), frames.friction)


def pair_contacts(frames: PlanFrames, i: int, j: int) -> list[Contact]:
    """Where blocks ``i`` and ``j`` touch: one rests on the other, or their sides meet."""
    prints, bottoms, tops = frames.prints, frames.bottoms, frames.tops
    overlap = prints[i].intersection(prints[j])
    if overlap.area > MIN_CONTACT_AREA_MM2 and overlap.geom_type == "Polygon":
        contacts = []
        for upper, lower in ((i, j), (j, i)):
            if abs(bottoms[upper] - tops[lower]) <= CONTACT_TOL_MM:
                z = (bottoms[upper] + tops[lower]) / 2.0
                points = _polygon_points(overlap, z)
                up = np.array([0.0, 0.0, 1.0])
                contacts.append(Contact(upper, lower, points, up, frames.friction))
        return contacts
    low, high = max(bottoms[i], bottoms[j]), min(tops[i], tops[j])
    if high - low <= CONTACT_TOL_MM or overlap.area > MIN_CONTACT_AREA_MM2:
        return []
    curved = frames.curved[i] or frames.curved[j]
    side = _side_contact(i, j, prints, frames.centres, (low, high), curved, frames.friction)
    return [] if side is None else [side]


def plan_contacts(
    plan: AssemblyPlan, params: PhysicsParams = PHYSICS
) -> tuple[list[RigidBlock], list[Contact]]:
    """Blocks and contacts of a plan whose heights are resolved (plan frame; metres)."""
    frames = plan_frames(plan, params)
    return frames.blocks, frame_contacts(frames)


def frame_contacts(frames: PlanFrames) -> list[Contact]:
    """Every contact of blocks at their frames: with the table, and between pairs whose
    footprints come within ``SIDE_CONTACT_TOL_MM``."""
    contacts = [c for i in range(len(frames.blocks)) if (c := ground_contact(frames, i))]
    grown = [p.buffer(SIDE_CONTACT_TOL_MM) for p in frames.prints]
    tree = STRtree(grown)
    for i in range(len(frames.blocks)):
        for j in (int(k) for k in tree.query(grown[i])):
            if j > i:
                contacts.extend(pair_contacts(frames, i, j))
    return contacts


def check_equilibrium(plan: AssemblyPlan, params: PhysicsParams = PHYSICS) -> EquilibriumResult:
    """Can contact forces hold the whole plan (heights resolved) in equilibrium?"""
    blocks, contacts = plan_contacts(plan, params)
    return solve_equilibrium(blocks, contacts, gravity=params.gravity)


def prefix_equilibria(
    plan: AssemblyPlan, params: PhysicsParams = PHYSICS
) -> list[EquilibriumResult]:
    """Equilibrium of every prefix of the build order: entry k holds blocks 0..k."""
    blocks, contacts = plan_contacts(plan, params)
    return contact_prefix_equilibria(blocks, contacts, params.gravity)


def contact_prefix_equilibria(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    gravity: float,
    proven: Sequence[bool] | None = None,
    *,
    tips: Sequence[bool] | None = None,
) -> list[EquilibriumResult]:
    """``prefix_equilibria`` of blocks and their contacts.

    Args:
        proven: per prefix, True where a proof (``stack_proof``) already showed that it
            stands: it is reported in equilibrium with no LP solved.
        tips: per prefix, True where a proof showed that it cannot stand: it is reported
            out of equilibrium with no LP solved (so with no residuals, and no block named).
    """
    n = len(blocks)
    results: list[EquilibriumResult | None] = []
    for k in range(n):
        if proven is not None and proven[k]:
            results.append(EquilibriumResult(True, [], [0.0] * (k + 1)))
        elif tips is not None and tips[k]:
            results.append(EquilibriumResult(False, [], []))
        else:
            results.append(None)
    if all(r is not None for r in results):
        return [r for r in results if r is not None]
    wrenches, owner = _wrench_matrix(list(blocks), list(contacts), FRICTION_CONE_FACETS)
    # a contact belongs to the prefix that holds both of its bodies
    needs = np.array([max(c.body, c.other) for c in contacts], dtype=int)
    solved = []
    for k, known in enumerate(results, start=1):
        if known is None:
            inside = np.flatnonzero(needs[owner] < k) if len(owner) else owner
            known = _least_residual(blocks[:k], wrenches[: 6 * k][:, inside], gravity)
        solved.append(known)
    return solved
