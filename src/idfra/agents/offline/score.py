"""The physical score that the offline Replanner and Selector rank plans by.

Issue 5: no missing blocks, then stable (``check_plan``: no geometry errors and nothing
moves under gravity), then robot success, then the number of blocks used. Compared as a
tuple, higher is better.
"""

from __future__ import annotations

from dataclasses import dataclass

from idfra.agents.base import IterationRecord
from idfra.check import CheckReport


@dataclass(frozen=True, order=True)
class PhysicalScore:
    no_missing: bool
    stable: bool
    robot_success: bool
    blocks_used: int

    def describe(self) -> str:
        parts = [
            "no missing blocks" if self.no_missing else "missing blocks",
            "stable" if self.stable else "unstable",
            "built by the robot" if self.robot_success else "not built by the robot",
            f"{self.blocks_used} blocks",
        ]
        return ", ".join(parts)


def physically_stable(report: CheckReport) -> bool:
    """Stands under gravity and has no geometry errors (missing blocks aside)."""
    return report.stable is True and all(not b.errors for b in report.blocks)


def score_check(report: CheckReport, robot_success: bool | None = None) -> PhysicalScore:
    """A plan's score from its check; without a build, robot success is predicted by
    whether every prefix of the build order stands (what the robot meets while building)."""
    if robot_success is None:
        robot_success = physically_stable(report) and report.stable_in_order is True
    return PhysicalScore(
        no_missing=not report.missing_blocks,
        stable=physically_stable(report),
        robot_success=bool(robot_success),
        blocks_used=len(report.blocks) - len(report.missing_blocks),
    )


def score_record(record: IterationRecord, *, predict: bool = False) -> PhysicalScore:
    """An iteration's score; robot success is the build's when there was one.

    Args:
        predict: without a build, predict robot success from the check (else it is False).
    """
    if record.build is not None:
        robot: bool | None = record.build.success
    else:
        robot = None if predict else False
    return score_check(record.check, robot)
