"""The offline Selector: physical order first, then the shape score (paper §III-E).

Plans with missing blocks lose to any plan without; then a stable plan beats an unstable
one, a plan the robot built beats one it did not, a plan whose placement margin is larger
beats one whose margin is below the robot's placement error (``Context.placement_error_mm``;
margins beyond it are equal); among those equal so far the higher shape score (from the
build as it stands) wins, then more blocks, then the later iteration. The ranking is
recorded as the ``bracket``.
"""

from __future__ import annotations

from dataclasses import asdict

from idfra.agents.base import Context, IterationRecord, Selection
from idfra.agents.offline.score import PhysicalScore, score_record
from idfra.agents.offline.shapes import record_shape


def _rank_key(
    item: tuple[PhysicalScore, float, int],
) -> tuple[bool, bool, bool, float, float, int, int]:
    score, shape, index = item
    return (
        score.no_missing,
        score.stable,
        score.robot_success,
        score.margin_mm,
        shape,
        score.blocks_used,
        index,
    )


class OfflineSelector:
    """Rule-based selection (the ``Selector`` protocol)."""

    def select(self, ctx: Context, history: list[IterationRecord]) -> Selection:
        if not history:
            raise ValueError("nothing to select from: the run has no iterations")
        scored = []
        for record in history:
            shape = record_shape(ctx.target, record)
            score = score_record(record, placement_error_mm=ctx.placement_error_mm)
            scored.append((score, shape.score if shape else 0.0, record.index))
        ranking = sorted(scored, key=_rank_key, reverse=True)
        best_score, best_shape, best_index = ranking[0]
        bracket = [
            {"rank": rank + 1, "iteration": index, **asdict(score), "shape_score": shape}
            for rank, (score, shape, index) in enumerate(ranking)
        ]
        physical_ties = [i for s, _, i in ranking if s == best_score]
        ties = [i for s, sh, i in ranking if s == best_score and sh == best_shape]
        reason = f"iteration {best_index} has the best physical score ({best_score.describe()})"
        if len(physical_ties) > 1:
            reason += (
                f" and, among {len(physical_ties)} such, the best shape score {best_shape:.3f}"
            )
        if len(ties) > 1:
            reason += (
                f"; tied with iteration(s) {', '.join(str(i) for i in ties[1:])}, the later wins"
            )
        if not best_score.no_missing:
            reason += "; every iteration misses blocks, so none is fully buildable"
        return Selection(iteration=best_index, reason=reason, bracket=bracket)
