"""Robot builds as the executor reports them, in a few lines, for agent tests."""

from __future__ import annotations

import math

from idfra.agents.base import BlockOutcome, BuildSummary


def outcome(
    index: int,
    name: str,
    planned: tuple[float, float, float],
    final: tuple[float, float, float],
    *,
    turned_rad: float = 0.0,
    instance: str | None = None,
) -> BlockOutcome:
    """One block's outcome; the error and ``ok`` follow from where it ended (10 mm / 0.1 rad)."""
    error = math.dist(planned, final)
    return BlockOutcome(
        index=index,
        name=name,
        instance=instance or f"block_{index}",
        planned_mm=planned,
        final_mm=final,
        error_mm=error,
        orientation_error_rad=turned_rad,
        ok=error <= 10.0 and turned_rad <= 0.1,
    )


def build_of(*outcomes: BlockOutcome, events: list[dict] | None = None) -> BuildSummary:
    correct = sum(o.ok for o in outcomes)
    return BuildSummary(
        success=correct == len(outcomes),
        blocks_correct=correct,
        blocks_total=len(outcomes),
        blocks=list(outcomes),
        events=events or [],
    )
