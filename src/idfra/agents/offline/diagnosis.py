"""What is physically wrong with one iteration, from facts only (no model).

The offline Judge words these issues as feedback; the offline Replanner acts on them.
Facts come from the iteration's check (missing blocks, geometry errors and warnings,
drift under gravity) and, when the robot built it, from the build (blocks that ended
away from their planned pose, and the executor's events).
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import asdict, dataclass

from idfra.agents.base import IterationRecord
from idfra.blocks import BlockSet
from idfra.check import BlockCheck
from idfra.config import PLACE_TOL_MM, PLACE_TOL_RAD
from idfra.geometry import (
    COM_OUTSIDE_SUPPORT,
    FLOATING,
    OUT_OF_WORKSPACE,
    OVERHANG,
    OVERLAP,
)
from idfra.inventory import allocate
from idfra.plan import AssemblyPlan
from idfra.reach import UNREACHABLE

MISSING = "missing"
UNSTABLE = "unstable"  # drifted under gravity in the check
MOVED = "moved"  # the robot's build left it off its pose
FELL = "fell"  # ... turned over
EVENT = "event"  # something the executor reported
UNUSED = "unused"
# geometry warnings: a design choice, not a defect, once the plan stood everywhere
WARNINGS = frozenset({OVERHANG, COM_OUTSIDE_SUPPORT})

# the repair verb each issue asks for (the first word of its suggestion)
ACTIONS = {
    MISSING: "substitute",
    FLOATING: "reseat",
    OVERLAP: "separate",
    OUT_OF_WORKSPACE: "recentre",
    UNREACHABLE: "reorder",
    OVERHANG: "support",
    COM_OUTSIDE_SUPPORT: "support",
    UNSTABLE: "steady",
    MOVED: "steady",
    FELL: "steady",
    EVENT: "steady",
    UNUSED: "use",
}


@dataclass(frozen=True)
class Issue:
    kind: str
    index: int | None  # plan index (0-based); the text says "step index + 1"
    name: str
    detail: str

    def to_json(self) -> dict[str, object]:
        return asdict(self)

    @property
    def step(self) -> str:
        return f"step {self.index + 1}" if self.index is not None else "the plan"


def diagnose(record: IterationRecord, blockset: BlockSet) -> list[Issue]:
    """Every physical issue of one iteration, in plan order, then unused block types."""
    issues: list[Issue] = []
    check = record.check
    names = [b.name for b in record.plan.blocks]
    missing = iter(check.missing_blocks)
    for block in check.blocks:
        name = block.name or (names[block.index] if block.index < len(names) else "")
        if block.instance is None:
            instance = next(missing, "an unavailable block")
            issues.append(Issue(MISSING, block.index, name, f"{instance} is not available"))
        for code in block.errors + block.warnings:
            issues.append(
                Issue(code, block.index, name, _issue_detail(code, check.suggested_order))
            )
        if block.left_its_place:
            issues.append(Issue(UNSTABLE, block.index, name, _drift_detail(block)))
    if record.build is not None:
        missing_steps = {b.index for b in check.blocks if b.instance is None}
        for outcome in record.build.blocks:
            if outcome.ok or outcome.index in missing_steps:
                continue
            if outcome.error_mm is None or outcome.orientation_error_rad is None:
                continue  # never built: nothing was measured
            fell = outcome.orientation_error_rad > PLACE_TOL_RAD
            how = "fell over" if fell else f"ended {outcome.error_mm:.0f} mm off its place"
            issues.append(
                Issue(
                    FELL if fell else MOVED,
                    outcome.index,
                    outcome.name,
                    f"in the robot's build it {how}",
                )
            )
        for event in record.build.events:
            index = event.block
            name = names[index] if index is not None and 0 <= index < len(names) else ""
            detail = event.detail.strip()
            issues.append(
                Issue(EVENT, index, name, f"{event.type.replace('_', ' ')}: {detail}".rstrip(": "))
            )
    issues.extend(unused_types(record, blockset))
    return issues


def _drift_detail(block: BlockCheck) -> str:
    """How the stability check's simulation moved a block: a fall, else the small move."""
    drift = block.displacement_mm or 0.0
    if drift > PLACE_TOL_MM:
        return f"moved {drift:.0f} mm under gravity"
    turn = math.degrees(block.rotation_change_rad or 0.0)
    return f"turned {turn:.1f}° and moved {drift:.1f} mm under gravity"


def _issue_detail(code: str, suggested_order: list[int] | None) -> str:
    text = code.replace("_", " ")
    if code == UNREACHABLE and suggested_order is not None:
        steps = ", ".join(str(k + 1) for k in suggested_order)
        text += f" in the planned order (steps in a reachable order: {steps})"
    return text


def stood_everywhere(record: IterationRecord) -> bool:
    """No geometry error, stable as a whole and at each build step, and built if it was."""
    return (
        record.check.ok
        and record.check.stable_in_order is not False
        and (record.build is None or record.build.success)
    )


def free_counts(plan: AssemblyPlan, blockset: BlockSet) -> Counter[str]:
    """How many of each type the plan leaves free (missing uses take none)."""
    allocation = allocate(plan, blockset)
    used = Counter(b.block_type.key for b in allocation.placed if b.block_type is not None)
    return Counter({t.key: t.count - used[t.key] for t in blockset.types})


def unused_types(record: IterationRecord, blockset: BlockSet) -> list[Issue]:
    free = free_counts(record.plan, blockset)
    return [
        Issue(UNUSED, None, t.label, f"{free[t.key]} of {t.count} unused")
        for t in blockset.types
        if free[t.key] > 0
    ]


_SUGGESTION = re.compile(r"^(?P<action>\w+)\b[^\d]*?\bstep (?P<step>\d+)", re.IGNORECASE)


def parse_suggestion(text: str) -> tuple[str, int] | None:
    """``("support", 4)`` from "support step 5 (head): ..."; None for other wording."""
    found = _SUGGESTION.match(text.strip())
    if found is None:
        return None
    return found.group("action").lower(), int(found.group("step")) - 1
