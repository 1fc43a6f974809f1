"""What ``idfra check`` reports beyond yes or no: how far the plan is from failing, and where.

Gathers the tilt margins (``idfra.margins``), the placement margins and the joints that open
(``idfra.joints``) of a plan whose heights are resolved, in the form the check report stores.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass, field

from pydantic import BaseModel

from idfra.joints import TABLE, analyse_joints, describe
from idfra.margins import equations as margin_equations
from idfra.margins import placement_margins, tilt_margin, tilt_margins
from idfra.plan import AssemblyPlan
from idfra.statics import GROUND_BODY, Contact, RigidBlock, plan_contacts


class FailingJoint(BaseModel):
    """A joint that opens: ``upper`` comes off ``lower`` (a block index, or "table")."""

    upper: int
    lower: int | str
    tension_n: float


@dataclass
class Robustness:
    """Margins per plan and per block, and what fails (empty when the plan stands)."""

    tilt_margin_deg: float | None = None  # the whole plan
    prefix_tilt_margin_deg: list[float] = field(default_factory=list)  # per block: up to it
    placement_margin_mm: list[float] = field(default_factory=list)  # per block
    failing_contacts: list[FailingJoint] = field(default_factory=list)
    failure: list[str] = field(default_factory=list)  # the lowest joints that open, in words
    moving: list[int] = field(default_factory=list)  # blocks that move

    @property
    def least_placement_margin_mm(self) -> float | None:
        return min(self.placement_margin_mm) if self.placement_margin_mm else None


def joint_failure(
    plan: AssemblyPlan,
    noun: str = "block",
    offset: int = 0,
    *,
    statics: tuple[list[RigidBlock], list[Contact]] | None = None,
) -> tuple[list[FailingJoint], list[str], list[int]]:
    """The joints that open in ``plan`` (heights resolved), in words (blocks named ``noun``
    and their index plus ``offset``), and the blocks that move.

    Args:
        statics: the plan's blocks and contacts (``statics.plan_contacts``), when known.
    """
    blocks, contacts = statics if statics is not None else plan_contacts(plan)
    analysis = analyse_joints(blocks, contacts)
    joints = [
        FailingJoint(
            upper=f.upper,
            lower=TABLE if f.lower == GROUND_BODY else f.lower,
            tension_n=round(f.tension_n, 4),
        )
        for f in analysis.failing
    ]
    return joints, describe(analysis, noun, offset), analysis.moving


def assess(
    plan: AssemblyPlan,
    prefix_standing: Sequence[bool] | None,
    standing: bool,
    *,
    margins: bool = True,
    tilt: bool = True,
    statics: tuple[list[RigidBlock], list[Contact]] | None = None,
) -> Robustness:
    """Margins (``margins``) and, when the plan does not stand, the joints that open.

    Args:
        tilt: with ``margins``, the tilt margins too (else the placement margins only).
        prefix_standing: per prefix of the build order, in equilibrium or not; None for plans
            judged whole only (no prefix or placement margins then).
        standing: the whole plan is in equilibrium.
        statics: the plan's blocks and contacts (``statics.plan_contacts``), when known.
    """
    found = Robustness()
    if not standing:
        found.failing_contacts, found.failure, found.moving = joint_failure(plan, statics=statics)
    if not margins:
        return found
    if prefix_standing is not None:
        if tilt:
            prefix = tilt_margins(plan, prefix_standing)
            found.prefix_tilt_margin_deg = [round(m.degrees, 3) for m in prefix]
            found.tilt_margin_deg = found.prefix_tilt_margin_deg[-1]
        found.placement_margin_mm = [m.mm for m in placement_margins(plan, prefix_standing)]
    elif tilt:
        blocks, contacts = statics if statics is not None else plan_contacts(plan)
        system, _ = margin_equations(blocks, contacts)
        found.tilt_margin_deg = round(tilt_margin(system, standing).degrees, 3)
    return found
