"""A proof of equilibrium without the LP, for stacks where every block has one support.

When each block of a prefix rests on exactly one surface (the table or one block below it)
and no side faces touch, the contacts form a tree and the rigid-block statics has a
closed form: the contact under a block carries the weight of everything it holds, so
equilibrium exists iff the centre of mass of every block and all it carries lies over the
convex hull of that contact (pure normal forces at the hull's vertices then balance every
block, and they lie inside every friction cone). The proof is only sufficient: a prefix it
cannot prove (a bridge, a side contact, a block past its edge) goes to the LP.

``margin`` is how far inside its hull the least-inside centre of mass lies (mm): how far
the structure is from tipping at its weakest joint. The closed form is also necessary: with
one bottom contact per block, that contact's normal forces alone carry the weight of what it
holds, and their centre of pressure lies in its hull; friction in the contact's plane adds
no moment about a horizontal axis. So a stack whose carried centre of mass lies outside its
support's hull (by ``STACK_TIP_MM``) cannot stand: it *tips* without an LP.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from idfra.config import PHYSICS, STACK_PROOF_TOL_MM, STACK_TIP_MM, PhysicsParams
from idfra.plan import AssemblyPlan
from idfra.statics import (
    GROUND_BODY,
    Contact,
    EquilibriumResult,
    RigidBlock,
    contact_prefix_equilibria,
    plan_contacts,
    solve_equilibrium,
)


@dataclass(frozen=True)
class StackProof:
    """Per prefix (entry k: blocks 0..k), the proven margin (mm), or None where no proof;
    whether the prefix is a stack shown to tip (a carried centre of mass outside its
    support by more than ``STACK_TIP_MM``); and its signed margin wherever it is a stack
    (negative: that far outside), None where it is not."""

    margins_mm: list[float | None]
    tips: list[bool] = field(default_factory=list)
    signed_mm: list[float | None] = field(default_factory=list)

    def tips_by(self, distance_mm: float) -> list[bool]:
        """Per prefix: a stack whose carried centre of mass lies more than ``distance_mm``
        outside its support."""
        return [m is not None and m < -distance_mm for m in self.signed_mm]

    @property
    def all_proven(self) -> bool:
        return all(m is not None for m in self.margins_mm)

    @property
    def least_margin_mm(self) -> float | None:
        """The smallest margin over every prefix; None unless every prefix is proven."""
        if not self.all_proven or not self.margins_mm:
            return None
        return min(m for m in self.margins_mm if m is not None)


def _supports(contacts: list[Contact], n: int) -> list[Contact | None] | None:
    """The one bottom contact of every block (None: unsupported); None if not a tree."""
    supports: list[Contact | None] = [None] * n
    for contact in contacts:
        if abs(float(contact.normal[2]) - 1.0) > 1e-9:
            return None  # side faces touch: forces may be shared sideways
        if supports[contact.body] is not None:
            return None  # two supports: statically indeterminate
        supports[contact.body] = contact
    return supports


def _convex_hull(points: np.ndarray) -> np.ndarray:
    """The convex hull (counter-clockwise vertices) of 2-D points: Andrew's monotone chain."""
    ordered = sorted({(float(x), float(y)) for x, y in points})
    if len(ordered) < 3:
        return np.array(ordered, dtype=float).reshape(-1, 2)

    def half(chain: list[tuple[float, float]]) -> list[tuple[float, float]]:
        out: list[tuple[float, float]] = []
        for p in chain:
            while len(out) >= 2:
                (ax, ay), (bx, by) = out[-2], out[-1]
                if (bx - ax) * (p[1] - ay) - (by - ay) * (p[0] - ax) > 0.0:
                    break
                out.pop()
            out.append(p)
        return out[:-1]

    return np.array(half(ordered) + half(ordered[::-1]), dtype=float)


def _hull_margin_mm(hull: Sequence[Sequence[float]], com_xy: Sequence[float]) -> float:
    """Signed distance (mm) of a point inside a contact's hull (``_convex_hull`` of its
    points; negative: outside). Plain floats: a hull has a handful of vertices, and this
    runs once per block of every prefix."""
    px, py = float(com_xy[0]), float(com_xy[1])
    n = len(hull)
    if n == 0:
        return -float("inf")
    edges = [(hull[i], hull[(i + 1) % n]) for i in range(n)]
    distance = 1000.0 * min(_segment_distance(a, b, px, py) for a, b in edges)
    if n < 3:  # a degenerate contact (a point or a line) holds nothing
        return -distance
    # counter-clockwise: the point is inside iff it lies left of every edge
    inside = all((b[0] - a[0]) * (py - a[1]) - (b[1] - a[1]) * (px - a[0]) > 0.0 for a, b in edges)
    return distance if inside else -distance


def _segment_distance(a: Sequence[float], b: Sequence[float], px: float, py: float) -> float:
    """The distance from a point to the segment a-b."""
    ex, ey = b[0] - a[0], b[1] - a[1]
    length2 = ex * ex + ey * ey
    t = ((px - a[0]) * ex + (py - a[1]) * ey) / (length2 if length2 > 0.0 else 1.0)
    t = min(max(t, 0.0), 1.0)
    dx, dy = a[0] + t * ex - px, a[1] + t * ey - py
    return math.sqrt(dx * dx + dy * dy)


def _prefix_margin(
    blocks: list[RigidBlock],
    supports: list[Contact | None],
    hulls: dict[int, list[list[float]]],
    k: int,
) -> float | None:
    """The least margin of blocks 0..k-1 (negative: a carried centre of mass lies outside
    its support), or None if they are not a tree of single supports.

    Args:
        supports: the one bottom contact of each of the k blocks (None: unsupported).
        hulls: the convex hull of each contact's points, by ``id`` of the contact.
    """
    parent = []
    for i in range(k):
        support = supports[i]
        if support is None or support.other >= k:
            return None  # its support is not built yet: only the LP can judge it
        parent.append(support.other)
    depth = [0] * k
    for i in range(k):
        j, steps = i, 0
        while parent[j] != GROUND_BODY:
            j = parent[j]
            steps += 1
            if steps > k:
                return None  # a cycle of supports: not a stack
        depth[i] = steps
    mass = np.array([b.mass_kg for b in blocks[:k]])
    moment = np.array([b.mass_kg * b.com_m[:2] for b in blocks[:k]])
    margin = float("inf")
    for i in sorted(range(k), key=lambda i: -depth[i]):  # children before their supports
        support = supports[i]
        assert support is not None
        margin = min(margin, _hull_margin_mm(hulls[id(support)], moment[i] / mass[i]))
        if parent[i] != GROUND_BODY:
            mass[parent[i]] += mass[i]
            moment[parent[i]] += moment[i]
    return margin


def prove_stack(plan: AssemblyPlan, params: PhysicsParams = PHYSICS) -> StackProof:
    """Prove every prefix of the build order that is a stack standing inside its supports."""
    blocks, contacts = plan_contacts(plan, params)
    return _prove(blocks, contacts)


def _prove(blocks: list[RigidBlock], contacts: list[Contact]) -> StackProof:
    """Each prefix on its own contacts (those between its blocks and with the table): a
    block that a later block also supports is still a stack's block until that one comes."""
    hulls = {id(c): _convex_hull(c.points_m[:, :2]).tolist() for c in contacts}
    margins: list[float | None] = []
    tips: list[bool] = []
    signed: list[float | None] = []
    for k in range(1, len(blocks) + 1):
        supports = _supports([c for c in contacts if max(c.body, c.other) < k], k)
        margin = None if supports is None else _prefix_margin(blocks, supports, hulls, k)
        margins.append(margin if margin is not None and margin > STACK_PROOF_TOL_MM else None)
        tips.append(margin is not None and margin < -STACK_TIP_MM)
        signed.append(margin)
    return StackProof(margins, tips, signed)


@dataclass(frozen=True)
class PlanStatics:
    """A plan's rigid blocks and contacts, the equilibrium of every prefix, and the proof."""

    blocks: list[RigidBlock]
    contacts: list[Contact]
    prefixes: list[EquilibriumResult]  # entry k: blocks 0..k
    proof: StackProof
    far: bool | None = None  # what ``plan_statics``' ``prove_whole`` found (None: not asked)

    def solve_whole(self, gravity: float = PHYSICS.gravity) -> EquilibriumResult:
        """The whole plan's equilibrium by the LP (its residuals and unbalanced blocks)."""
        return solve_equilibrium(self.blocks, self.contacts, gravity=gravity)


def plan_statics(
    plan: AssemblyPlan,
    params: PhysicsParams = PHYSICS,
    *,
    solve_tipping_whole: bool = True,
    prove_whole: Callable[[list[RigidBlock], list[Contact]], bool] | None = None,
) -> PlanStatics:
    """Equilibrium of every prefix: in closed form where the proof holds (it stands, or it
    tips), by the LP (``statics.contact_prefix_equilibria``) for the others; with the
    contacts it used.

    Args:
        solve_tipping_whole: the whole plan goes to the LP even when it is shown to tip, so
            that its result names the blocks the LP cannot balance; False leaves it to the
            caller (``PlanStatics.solve_whole``), which may not need them.
        prove_whole: a test of the whole plan's blocks and contacts that implies its
            equilibrium (``proven``' margin proof), asked where the whole plan is not a
            stack; where it holds, the whole plan needs no equilibrium LP. Its answer is
            ``PlanStatics.far``.
    """
    blocks, contacts = plan_contacts(plan, params)
    proof = _prove(blocks, contacts)
    proven = [m is not None for m in proof.margins_mm]
    far = None
    if prove_whole is not None and blocks and proof.signed_mm[-1] is None:
        far = prove_whole(blocks, contacts)
        proven[-1] = far
    tips = [*proof.tips[:-1], proof.tips[-1] and not solve_tipping_whole] if blocks else []
    prefixes = contact_prefix_equilibria(blocks, contacts, params.gravity, proven, tips=tips)
    return PlanStatics(blocks, contacts, prefixes, proof, far)


def prefix_statics(
    plan: AssemblyPlan, params: PhysicsParams = PHYSICS
) -> tuple[list[EquilibriumResult], StackProof]:
    """``plan_statics``: the equilibrium of every prefix, and the proof."""
    found = plan_statics(plan, params)
    return found.prefixes, found.proof
