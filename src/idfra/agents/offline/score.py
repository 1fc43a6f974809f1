"""The physical score that the offline Replanner and Selector rank plans by.

No missing blocks, then stable (``check_plan``: no geometry errors and nothing moves under
gravity), then robot success, then the placement margin up to the robot's placement error
(a design that a misplaced block can topple is fragile; beyond the error more margin buys
nothing), then the number of blocks used. Compared as a tuple, higher is better.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass

from idfra.agents.base import IterationRecord
from idfra.check import CheckReport
from idfra.config import DEFAULT_PLACEMENT_ERROR_MM


@functools.total_ordering
@dataclass(frozen=True)
class PhysicalScore:
    no_missing: bool
    stable: bool
    robot_success: bool
    blocks_used: int
    # the least placement margin of a stable plan, capped at the robot's placement error
    # (mm); 0 when unstable or not measured
    margin_mm: float = 0.0

    @property
    def key(self) -> tuple[bool, bool, bool, float, int]:
        return (self.no_missing, self.stable, self.robot_success, self.margin_mm, self.blocks_used)

    def __lt__(self, other: object) -> bool:
        if not isinstance(other, PhysicalScore):
            return NotImplemented
        return self.key < other.key

    def describe(self) -> str:
        parts = [
            "no missing blocks" if self.no_missing else "missing blocks",
            "stable" if self.stable else "unstable",
            "built by the robot" if self.robot_success else "not built by the robot",
        ]
        if self.margin_mm > 0:
            parts.append(f"placement margin {self.margin_mm:.1f} mm")
        parts.append(f"{self.blocks_used} blocks")
        return ", ".join(parts)


def physically_stable(report: CheckReport) -> bool:
    """Stands under gravity and has no geometry errors (missing blocks aside)."""
    return report.stable is True and all(not b.errors for b in report.blocks)


def capped_margin(report: CheckReport, placement_error_mm: float) -> float:
    """The plan's least placement margin up to ``placement_error_mm``; 0 if it does not stand
    (or its margins were not measured)."""
    margin = report.placement_margin_mm
    if margin is None or not physically_stable(report):
        return 0.0
    return round(min(max(margin, 0.0), placement_error_mm), 1)


def score_check(
    report: CheckReport,
    robot_success: bool | None = None,
    placement_error_mm: float = DEFAULT_PLACEMENT_ERROR_MM,
) -> PhysicalScore:
    """A plan's score from its check; without a build, robot success is predicted by
    whether every prefix of the build order stands (what the robot meets while building)."""
    if robot_success is None:
        robot_success = physically_stable(report) and report.stable_in_order is True
    return PhysicalScore(
        no_missing=not report.missing_blocks,
        stable=physically_stable(report),
        robot_success=bool(robot_success),
        blocks_used=len(report.blocks) - len(report.missing_blocks),
        margin_mm=capped_margin(report, placement_error_mm),
    )


def score_record(
    record: IterationRecord,
    *,
    predict: bool = False,
    placement_error_mm: float = DEFAULT_PLACEMENT_ERROR_MM,
) -> PhysicalScore:
    """An iteration's score; robot success is the build's when there was one.

    Args:
        predict: without a build, predict robot success from the check (else it is False).
    """
    if record.build is not None:
        robot: bool | None = record.build.success
    else:
        robot = None if predict else False
    return score_check(record.check, robot, placement_error_mm)
