"""Blox-Net's ``get_best_assembly`` with stability on (reference §3.3), without the tournament.

Stable candidates first (all of them when none is stable), then the highest rating; a tie
goes to the earlier candidate (the release would run a pairwise tournament among ties).
Without ratings (offline agent) the physical score (``agents.offline.score``) ranks them.
"""

from __future__ import annotations

from dataclasses import dataclass

from idfra.agents.offline import PhysicalScore


@dataclass(frozen=True)
class Contender:
    index: int
    stable: bool
    rating: int | None  # None: not rated (offline agent, or the rating failed)
    score: PhysicalScore


@dataclass(frozen=True)
class Choice:
    index: int
    reason: str


def select_best(contenders: list[Contender]) -> Choice:
    """The winning candidate and why it won."""
    if not contenders:
        raise ValueError("no candidate to select from")
    stable = [c for c in contenders if c.stable]
    pool = stable or contenders
    why = (
        f"{len(stable)} of {len(contenders)} candidates stable"
        if stable
        else f"none of the {len(contenders)} candidates is stable, so all were kept"
    )
    rated = [c for c in pool if c.rating is not None]
    if rated:
        best = max(c.rating for c in rated)  # type: ignore[type-var]
        tied = [c for c in rated if c.rating == best]
        winner = tied[0]
        why += f"; highest rating {best}/5"
        if len(tied) > 1:
            why += f" shared by candidates {[c.index for c in tied]}: the earliest wins"
        return Choice(winner.index, why)
    best_score = max(c.score for c in pool)
    tied = [c for c in pool if c.score == best_score]
    why += f"; no ratings: best physical score ({_describe(best_score)})"
    if len(tied) > 1:
        why += f" shared by candidates {[c.index for c in tied]}: the earliest wins"
    return Choice(tied[0].index, why)


def _describe(score: PhysicalScore) -> str:
    # no robot builds here: robot success is only predicted from the prefix check
    return ", ".join(
        [
            "no missing blocks" if score.no_missing else "missing blocks",
            "stable" if score.stable else "unstable",
            f"{score.blocks_used} blocks",
        ]
    )
