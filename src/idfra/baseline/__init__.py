"""Baselines to compare IDfRA against: Blox-Net (Goldberg et al., 2024), as the release does
it with its known bugs fixed (see ``bloxnet`` for each fix and each remaining difference).

Public API:
    BloxNet(ctx, designer_for=..., corrector=..., rater=..., root=...)
        .run(candidates, corrections) -> (results, selected index, reason)
        .write_summary(...) -> the ``bloxnet.json`` object
    first_unstable(plan) -> Instability | None   the prefix-by-prefix stability check
    LLMCorrector, OfflineCorrector               a corrected plan for a named fall
    LLMRater                                     guesses then a 1-5 rating (stage "bloxnet.rate")
    select_best(contenders) -> Choice            stable first, then rating, ties to the earlier
"""

from idfra.baseline.bloxnet import (
    DEFAULT_CANDIDATES,
    DEFAULT_CORRECTIONS,
    MAX_CANDIDATES,
    MAX_CORRECTIONS,
    BloxNet,
    CandidateResult,
    is_stable,
)
from idfra.baseline.correction import CORRECT_STAGE, LLMCorrector, OfflineCorrector
from idfra.baseline.rating import RATE_STAGE, LLMRater, Rating
from idfra.baseline.selection import Choice, Contender, select_best
from idfra.baseline.stability import Instability, first_unstable

__all__ = [
    "CORRECT_STAGE",
    "DEFAULT_CANDIDATES",
    "DEFAULT_CORRECTIONS",
    "MAX_CANDIDATES",
    "MAX_CORRECTIONS",
    "RATE_STAGE",
    "BloxNet",
    "CandidateResult",
    "Choice",
    "Contender",
    "Instability",
    "LLMCorrector",
    "LLMRater",
    "OfflineCorrector",
    "Rating",
    "first_unstable",
    "is_stable",
    "select_best",
]
