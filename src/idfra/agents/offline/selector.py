"""The offline Selector: the best physical score over all iterations (paper §III-E).

Plans with missing blocks lose to any plan without; then a stable plan beats an unstable
one, a plan the robot built beats one it did not, more blocks beat fewer, and among
equals the later iteration wins. The ranking is recorded as the ``bracket``.
"""

from __future__ import annotations

from dataclasses import asdict

from idfra.agents.base import Context, IterationRecord, Selection
from idfra.agents.offline.score import score_record


class OfflineSelector:
    """Rule-based selection (the ``Selector`` protocol)."""

    def select(self, ctx: Context, history: list[IterationRecord]) -> Selection:
        if not history:
            raise ValueError("nothing to select from: the run has no iterations")
        scored = [(score_record(r), r.index) for r in history]
        ranking = sorted(scored, key=lambda item: (item[0], item[1]), reverse=True)
        best_score, best_index = ranking[0]
        bracket = [
            {"rank": rank + 1, "iteration": index, **asdict(score)}
            for rank, (score, index) in enumerate(ranking)
        ]
        ties = [i for s, i in ranking if s == best_score]
        reason = f"iteration {best_index} has the best physical score ({best_score.describe()})"
        if len(ties) > 1:
            reason += (
                f"; tied with iteration(s) {', '.join(str(i) for i in ties[1:])}, the later wins"
            )
        if not best_score.no_missing:
            reason += "; every iteration misses blocks, so none is fully buildable"
        return Selection(iteration=best_index, reason=reason, bracket=bracket)
