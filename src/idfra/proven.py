"""A proof that a plan stands with room to spare, for plans that are not stacks.

The stack proof (``stack_proof``) measures how far inside its support every carried centre
of mass lies; a bridge, or any block on two supports, is statically indeterminate and has
no such closed form. The equivalent for any plan is the equilibrium LP (``statics``) with
every contact polygon shrunk inward by a margin d: the forces then act at the vertices of
the shrunk polygon, so each contact's resultant lies at least d inside every edge of the
contact. If that LP is in equilibrium, the plan stands with its resultants d inside every
contact edge. For a stack this is exactly the stack margin: a centre of mass lies d inside a
convex hull iff it lies in the hull shrunk by d.

Only the bottom faces count: a side contact (a vertical face pressed against a neighbour)
is left out. Forces there are internal squeezes that a simulation spawned at the planned
poses never builds up, so a proof must not lean on them; leaving a contact out only makes
the LP harder to satisfy, so what it proves holds with the contact too.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
from shapely.geometry import MultiPoint, Polygon

from idfra.config import PHYSICS, PROVEN_MARGIN_MM
from idfra.stack_proof import PlanStatics
from idfra.statics import Contact, RigidBlock, solve_equilibrium


def shrunk_contact(contact: Contact, margin_mm: float) -> Contact | None:
    """A bottom-face contact with its polygon (seen from above) shrunk inward by
    ``margin_mm``; None when nothing is left of it. A side contact, seen from above, is a
    line: nothing is left of it."""
    points = contact.points_m
    hull = MultiPoint([(float(x), float(y)) for x, y in points[:, :2] * 1000.0]).convex_hull
    if not isinstance(hull, Polygon):
        return None  # a point or a line holds nothing once shrunk
    inner = hull.buffer(-margin_mm, join_style="mitre")
    if not isinstance(inner, Polygon) or inner.is_empty or inner.area <= 0.0:
        return None
    xy = np.asarray(inner.exterior.coords)[:-1] / 1000.0
    z = np.full((len(xy), 1), float(np.mean(points[:, 2])))
    return Contact(
        contact.body, contact.other, np.hstack([xy, z]), contact.normal, contact.friction
    )


def stands_with_margin(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    margin_mm: float,
    *,
    gravity: float = PHYSICS.gravity,
) -> bool:
    """Does the plan stand on its bottom faces with every contact's resultant at least
    ``margin_mm`` inside every edge of that contact? One LP."""
    shrunk = [c for contact in contacts if (c := shrunk_contact(contact, margin_mm)) is not None]
    return solve_equilibrium(blocks, shrunk, gravity=gravity).equilibrium


def margin_proof(blocks: list[RigidBlock], contacts: list[Contact]) -> bool:
    """``stands_with_margin`` by ``PROVEN_MARGIN_MM``: for ``plan_statics``' ``prove_whole``."""
    return stands_with_margin(blocks, contacts, PROVEN_MARGIN_MM)


def far_from_tipping(found: PlanStatics, margin_mm: float = PROVEN_MARGIN_MM) -> bool:
    """Does the whole plan stand with ``margin_mm`` to spare? The stack proof's margin where
    the plan is a stack (no LP), else ``stands_with_margin`` (one LP) if it stands at all."""
    margin = found.proof.margins_mm[-1] if found.blocks else None
    if margin is not None:
        return margin >= margin_mm
    if not found.blocks or found.proof.signed_mm[-1] is not None:
        return False  # a stack that is not proven: on or past its edge
    if found.far is not None and margin_mm == PROVEN_MARGIN_MM:
        return found.far  # ``plan_statics`` asked ``margin_proof`` already
    if not found.prefixes[-1].equilibrium:
        return False
    return stands_with_margin(found.blocks, found.contacts, margin_mm)
