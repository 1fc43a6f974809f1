"""Which joint of a plan opens, and which blocks it lets move.

Rigid-block equilibrium analysis finds where a structure fails by letting its contacts pull:
every contact point may carry, besides its compressive friction-cone forces, a tension along
the contact normal, at a cost per newton. The least-tension equilibrium puts tension only
where compression alone cannot hold, so the joints with tension are the ones that open. A
block no contact can hold at all (it floats) keeps a residual instead, at a far higher cost.

The lowest opening joints (those whose upper block is not itself carried by another opening
joint) name what moves: the upper block and every block resting on it, directly or through
others. The direction is the carried blocks' centre of mass seen from the joint's contact.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from scipy.sparse import coo_matrix
from shapely.geometry import MultiPoint, Point

from idfra.config import (
    FRICTION_CONE_FACETS,
    OPENING_TENSION_FRACTION,
    PHYSICS,
    STATICS_RESIDUAL_PENALTY,
    STATICS_RESIDUAL_TOL,
)
from idfra.lp import minimise
from idfra.statics import (
    GROUND_BODY,
    Contact,
    RigidBlock,
    cone_edges,
    equation_scale,
    wrench_triplets,
)

TABLE = "table"
# a direction component counts when it is at least this share of the offset (about 22.5°)
DIRECTION_COMPONENT_SHARE = 0.38


@dataclass(frozen=True)
class FailingContact:
    """A joint that opens: ``upper`` lifts off (or slides on) ``lower``."""

    upper: int
    lower: int  # a block index, or ``GROUND_BODY``
    tension_n: float

    def to_json(self) -> dict[str, int | str | float]:
        lower: int | str = TABLE if self.lower == GROUND_BODY else self.lower
        return {"upper": self.upper, "lower": lower, "tension_n": round(self.tension_n, 4)}


@dataclass(frozen=True)
class Opening:
    """What moves where a lowest joint opens."""

    upper: int
    lowers: list[int]  # what it comes off (``GROUND_BODY`` for the table), ascending
    carried: list[int]  # ``upper`` and every block resting on it, ascending
    tips: bool  # the carried blocks' centre of mass is past the contact's edge
    direction: str  # "+x", "-x+y", ...; "" when the centre of mass is over the contact's middle
    hangs: bool = False  # ``upper`` was held under what it comes off: it drops


@dataclass(frozen=True)
class JointAnalysis:
    failing: list[FailingContact]  # every opening joint, lowest contact first
    openings: list[Opening]  # the lowest ones
    unsupported: list[int]  # blocks no contact can hold at all
    moving: list[int]  # every block that moves: carried by a lowest joint, or unsupported


def _carried(contacts: Sequence[Contact], n: int) -> list[set[int]]:
    """Per block: it and every block resting on it, directly or through others."""
    above: list[list[int]] = [[] for _ in range(n)]
    for contact in contacts:
        if contact.other != GROUND_BODY and contact.normal[2] > 0.5:
            above[contact.other].append(contact.body)
    carried: list[set[int]] = []
    for start in range(n):
        seen = {start}
        stack = [start]
        while stack:
            for nxt in above[stack.pop()]:
                if nxt not in seen:
                    seen.add(nxt)
                    stack.append(nxt)
        carried.append(seen)
    return carried


def _direction(offset: np.ndarray) -> str:
    length = float(np.linalg.norm(offset))
    if length < 1e-9:
        return ""
    parts = []
    for axis, value in zip("xy", offset, strict=True):
        if abs(value) >= DIRECTION_COMPONENT_SHARE * length:
            parts.append(("+" if value > 0 else "-") + axis)
    return "".join(parts)


def _opening(
    upper: int,
    joints: list[tuple[int, Contact]],
    blocks: Sequence[RigidBlock],
    carried: set[int],
) -> Opening:
    """``upper`` coming off each (lower, contact) of ``joints``, carrying ``carried``."""
    masses = np.array([blocks[k].mass_kg for k in sorted(carried)])
    coms = np.array([blocks[k].com_m[:2] for k in sorted(carried)])
    com = (masses[:, None] * coms).sum(axis=0) / masses.sum()
    points = np.vstack([c.points_m[:, :2] for _, c in joints])
    region = MultiPoint([tuple(p) for p in points]).convex_hull
    centre = Point(float(com[0]), float(com[1]))
    tips = region.area > 0 and not region.buffer(1e-9).contains(centre)
    if tips:
        edge = region.exterior.interpolate(region.exterior.project(centre))
        offset = com - np.array([edge.x, edge.y])
    else:
        middle = region.centroid
        offset = com - np.array([middle.x, middle.y])
    lowers = sorted({lower for lower, _ in joints})
    # under a contact whose normal points up into the other block: nothing holds it from below
    hangs = any(c.body != upper and c.normal[2] > 0.5 for _, c in joints)
    return Opening(upper, lowers, sorted(carried), bool(tips), _direction(offset), hangs)


def analyse_joints(
    blocks: Sequence[RigidBlock],
    contacts: Sequence[Contact],
    *,
    gravity: float = PHYSICS.gravity,
    facets: int = FRICTION_CONE_FACETS,
) -> JointAnalysis:
    """The least-tension equilibrium of ``blocks`` and what it says opens."""
    n = len(blocks)
    if n == 0:
        return JointAnalysis([], [], [], [])
    cones = wrench_triplets(blocks, contacts, lambda c: cone_edges(c.normal, c.friction, facets))
    pulls = wrench_triplets(blocks, contacts, lambda c: -np.asarray(c.normal)[None, :])
    scale = equation_scale(blocks) * abs(gravity)
    rows = 6 * n
    first_pull = cones.shape[1]
    first_slack = first_pull + pulls.shape[1]
    slack_rows = np.arange(rows)
    a_eq = coo_matrix(
        (
            np.concatenate(
                [
                    cones.vals / scale[cones.rows],
                    pulls.vals / scale[pulls.rows],
                    np.ones(rows),
                    -np.ones(rows),
                ]
            ),
            (
                np.concatenate([cones.rows, pulls.rows, slack_rows, slack_rows]),
                np.concatenate(
                    [
                        cones.cols,
                        pulls.cols + first_pull,
                        first_slack + slack_rows,
                        first_slack + rows + slack_rows,
                    ]
                ),
            ),
        ),
        shape=(rows, first_slack + 2 * rows),
    ).tocsc()
    weight = sum(b.mass_kg for b in blocks) * abs(gravity)
    cost = np.concatenate(
        [
            np.zeros(first_pull),
            np.full(pulls.shape[1], 1.0 / weight),
            np.full(2 * rows, STATICS_RESIDUAL_PENALTY),
        ]
    )
    rhs = np.zeros(rows)
    rhs[2::6] = 1.0  # the weights, scaled by themselves (gravity is negative)
    width = len(cost)
    x = minimise(cost, a_eq, rhs, np.zeros(width), np.full(width, np.inf), what="joint-tension")
    tension = np.bincount(pulls.owner, weights=x[first_pull:first_slack], minlength=len(contacts))
    slack = x[first_slack : first_slack + rows] + x[first_slack + rows :]
    unsupported = [
        int(i) for i in np.flatnonzero(slack.reshape(n, 6).sum(axis=1) > STATICS_RESIDUAL_TOL)
    ]
    opened = [
        (contact, float(t))
        for contact, t in zip(contacts, tension, strict=True)
        if t > OPENING_TENSION_FRACTION * weight
    ]
    opened.sort(key=lambda ct: (float(ct[0].points_m[:, 2].min()), ct[0].body, ct[0].other))
    kept = [c for c in contacts if not any(c is o for o, _ in opened)]
    oriented = _oriented(opened, _grounded(kept, n))
    carried = _carried(contacts, n)
    # a block that comes off what it was under, or off a side, carries what still rests on it
    carried_kept = _carried(kept, n)
    for upper, lower, _, _ in oriented:
        if lower != GROUND_BODY and lower in carried[upper]:
            carried[upper] = carried_kept[upper]
    uppers = sorted({upper for upper, _, _, _ in oriented})
    lowest = [u for u in uppers if not any(u in carried[v] for v in uppers if v != u)]
    openings = [
        _opening(u, [(lo, c) for up, lo, c, _ in oriented if up == u], blocks, carried[u])
        for u in lowest
    ]
    moving: set[int] = set()
    for opening in openings:
        moving |= set(opening.carried)
    for block in unsupported:
        moving |= carried[block]
    failing = [FailingContact(upper, lower, t) for upper, lower, _, t in oriented]
    return JointAnalysis(failing, openings, unsupported, sorted(moving))


def _grounded(contacts: Sequence[Contact], n: int) -> set[int]:
    """The blocks joined to the table through ``contacts`` (either way across each)."""
    links: list[list[int]] = [[] for _ in range(n)]
    grounded: set[int] = set()
    for contact in contacts:
        if contact.other == GROUND_BODY:
            grounded.add(contact.body)
        else:
            links[contact.body].append(contact.other)
            links[contact.other].append(contact.body)
    stack = list(grounded)
    while stack:
        for nxt in links[stack.pop()]:
            if nxt not in grounded:
                grounded.add(nxt)
                stack.append(nxt)
    return grounded


def _oriented(
    opened: list[tuple[Contact, float]], grounded: set[int]
) -> list[tuple[int, int, Contact, float]]:
    """Each opening joint as (the block that moves, what it leaves, contact, tension): the
    contact's ``body`` unless only its ``other`` has lost its way to the table once the open
    joints let go (a block hung on a wall's side, or hanging under the block above it)."""
    out = []
    for contact, tension in opened:
        upper, lower = contact.body, contact.other
        if lower != GROUND_BODY and upper in grounded and lower not in grounded:
            upper, lower = lower, upper
        out.append((upper, lower, contact, tension))
    return out


def ranges(indices: Sequence[int]) -> str:
    """``[1, 2, 3, 5]`` as "1–3, 5"."""
    parts: list[str] = []
    ordered = sorted(indices)
    start = 0
    for k in range(1, len(ordered) + 1):
        if k == len(ordered) or ordered[k] != ordered[k - 1] + 1:
            a, b = ordered[start], ordered[k - 1]
            parts.append(str(a) if a == b else f"{a}\u2013{b}")
            start = k
    return ", ".join(parts)


def describe(analysis: JointAnalysis, noun: str = "block", offset: int = 0) -> list[str]:
    """Each lowest opening joint (and each block nothing holds) in words: "blocks 1–3 tip
    off block 0 towards +x". ``noun`` and ``offset`` name the blocks ("step", 1: steps)."""

    def named(indices: Sequence[int]) -> str:
        numbers = [i + offset for i in indices]
        return f"{noun}{'s' if len(numbers) > 1 else ''} {ranges(numbers)}"

    lines = []
    for opening in analysis.openings:
        several = len(opening.carried) > 1
        verb = ("drop" if opening.hangs else "tip" if opening.tips else "slide") + (
            "" if several else "s"
        )
        blocks = [i for i in opening.lowers if i != GROUND_BODY]
        under = [named(blocks)] if blocks else []
        if GROUND_BODY in opening.lowers:
            under.append("the table")
        preposition = "from under" if opening.hangs else "off" if opening.tips else "on"
        line = f"{named(opening.carried)} {verb} {preposition} {' and '.join(under)}"
        if opening.direction:
            line += f" towards {opening.direction}"
        lines.append(line)
    for block in analysis.unsupported:
        if not any(block in o.carried for o in analysis.openings):
            lines.append(f"{named([block])} has nothing that can hold it")
    return lines
