"""The Blox-Net baseline (reference §1-3): N independent designs, each checked block by block
and corrected up to K times, rated, and the best selected.

What it keeps from the release: independent candidates, the four-stage design dialogue
(``LLMDesigner``), the prefix-by-prefix stability check, correction rounds in fresh
conversations naming the fallen block, guesses then a 1-5 rating, and selection by
stability then rating. What it fixes (reference §10-11): the design of the last correction
is checked too, every block of a prefix counts, the fall is reported in x, y and z, the
rating sees the settled render, a failed design or rating is recorded instead of silently
dropped, every candidate has its own sample key (no cache replays across candidates), and
ties go to the earlier candidate (no pairwise tournament).
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from idfra.agents.base import Context, Designer
from idfra.agents.offline import score_check
from idfra.baseline.rating import LLMRater, Rating
from idfra.baseline.selection import Contender, select_best
from idfra.baseline.stability import Instability, first_unstable
from idfra.check import CheckReport, check_plan
from idfra.config import (
    BLOXNET_CANDIDATES,
    BLOXNET_CORRECTIONS,
    BLOXNET_MAX_CANDIDATES,
    BLOXNET_MAX_CORRECTIONS,
)
from idfra.errors import LLMAnswerError
from idfra.llm import CallRecord, LLMClient
from idfra.plan import AssemblyPlan
from idfra.render import render_plan, save_png
from idfra.storage import write_json_atomic

DEFAULT_CANDIDATES = BLOXNET_CANDIDATES
DEFAULT_CORRECTIONS = BLOXNET_CORRECTIONS
MAX_CANDIDATES = BLOXNET_MAX_CANDIDATES
MAX_CORRECTIONS = BLOXNET_MAX_CORRECTIONS
OFFLINE_RATING_NOTE = (
    "offline agent: no vision model, so no guesses and no rating; "
    "candidates are ranked by their physical score"
)


class Corrector(Protocol):
    def correct(
        self,
        ctx: Context,
        plan: AssemblyPlan,
        report: CheckReport,
        instability: Instability,
        *,
        sample_key: str,
    ) -> AssemblyPlan: ...


class SampleTagged:
    """A client whose every sample key carries a tag, so each candidate is its own sample.

    ``LLMDesigner`` keys its calls "design-0"; without the tag the run's answer cache would
    replay candidate 0's design for every other candidate.
    """

    def __init__(self, client: LLMClient, tag: str) -> None:
        self.client = client
        self.tag = tag

    def _key(self, sample_key: str | int | None) -> str:
        return self.tag if sample_key is None else f"{sample_key}/{self.tag}"

    def ask_text(
        self, messages: Any, *, sample_key: str | int | None = None, **kwargs: Any
    ) -> tuple[str, CallRecord]:
        return self.client.ask_text(messages, sample_key=self._key(sample_key), **kwargs)

    def ask_json(
        self, messages: Any, schema: Any, *, sample_key: str | int | None = None, **kwargs: Any
    ) -> tuple[Any, CallRecord]:
        return self.client.ask_json(messages, schema, sample_key=self._key(sample_key), **kwargs)


def is_stable(report: CheckReport) -> bool:
    """Blox-Net's test: the plan stands, and so does every prefix of its build order."""
    return report.stable is True and report.stable_in_order is not False


@dataclass
class CandidateResult:
    """One design after its corrections: the plan, its check, its rating."""

    index: int
    plan: AssemblyPlan | None = None
    report: CheckReport | None = None
    corrections: list[dict[str, Any]] = field(default_factory=list)
    first_unstable: Instability | None = None
    rating: Rating | None = None
    rating_error: str | None = None
    error: str | None = None  # why there is no design at all

    @property
    def stable(self) -> bool:
        return self.report is not None and is_stable(self.report)

    def summary(self, folder: str) -> dict[str, Any]:
        return {
            "index": self.index,
            "plan": f"{folder}/plan.json" if self.plan is not None else None,
            "stable": self.stable,
            "corrections": self.corrections,
            "rating": self.rating.rating if self.rating else None,
            "guesses": self.rating.guesses if self.rating else None,
            "rating_error": self.rating_error,
            "missing_blocks": self.report.missing_blocks if self.report else None,
            "first_unstable": self.first_unstable.to_json() if self.first_unstable else None,
            "blocks": len(self.plan.blocks) if self.plan is not None else 0,
            "error": self.error,
        }


class BloxNet:
    """One baseline run: its context, agents and output directory.

    Args:
        ctx: the target and block set.
        designer_for: the Designer of candidate k (a fresh sample per candidate).
        corrector: asked for a corrected plan while a candidate is unstable.
        rater: rates each candidate's render (None: offline, no rating).
        root: the output directory.
        say: progress lines for a human.
    """

    def __init__(
        self,
        ctx: Context,
        *,
        designer_for: Callable[[int], Designer],
        corrector: Corrector,
        rater: LLMRater | None,
        root: Path,
        say: Callable[[str], None] = lambda _: None,
    ) -> None:
        self.ctx = ctx
        self.designer_for = designer_for
        self.corrector = corrector
        self.rater = rater
        self.root = Path(root)
        self.say = say

    def candidate_dir(self, index: int) -> Path:
        return self.root / "candidates" / f"{index:02d}"

    def run(
        self,
        candidates: int,
        corrections: int,
        *,
        parallel: int = 1,
        candidate_thread: Callable[[], AbstractContextManager[object]] = nullcontext,
    ) -> tuple[list[CandidateResult], int | None, str]:
        """Every candidate, then the selection: (results, selected index or None, reason).

        ``parallel`` candidates are worked on at once, in threads (each has its own designer,
        folder and simulator; a shared LLM client is thread-safe): a model-bound run waits for
        several answers at a time. Each such thread works inside ``candidate_thread()``. The
        results are in candidate order either way.
        """
        if parallel > 1 and candidates > 1:
            from concurrent.futures import ThreadPoolExecutor

            def in_thread(k: int) -> CandidateResult:
                with candidate_thread():
                    return self.candidate(k, corrections)

            with ThreadPoolExecutor(max_workers=min(parallel, candidates)) as pool:
                results = list(pool.map(in_thread, range(candidates)))
        else:
            results = [self.candidate(k, corrections) for k in range(candidates)]
        designed = [r for r in results if r.plan is not None and r.report is not None]
        if not designed:
            return results, None, "no candidate produced a design"
        choice = select_best(
            [
                Contender(
                    index=r.index,
                    stable=r.stable,
                    rating=r.rating.rating if r.rating else None,
                    score=score_check(r.report),  # type: ignore[arg-type]
                )
                for r in designed
            ]
        )
        return results, choice.index, choice.reason

    def candidate(self, index: int, corrections: int) -> CandidateResult:
        result = CandidateResult(index)
        folder = self.candidate_dir(index)
        key = f"bloxnet-candidate-{index}"
        try:
            plan = self.designer_for(index).design(self.ctx)
        except LLMAnswerError as err:
            result.error = f"design failed: {err}"
            self.say(f"candidate {index}: {result.error}")
            return result
        checked = check_plan(plan, self.ctx.blockset)
        plan, report = checked.plan, checked.report
        write_json_atomic(folder / "design_plan.json", plan.to_json())
        for round_ in range(1, corrections + 1):
            if is_stable(report):
                break
            instability = first_unstable(plan)
            if instability is None:
                break  # unstable for a reason no block names: nothing to tell the corrector
            entry: dict[str, Any] = {"round": round_, "instability": instability.to_json()}
            result.corrections.append(entry)
            self.say(
                f"candidate {index}: block {instability.index + 1} {instability.name!r} falls "
                f"({instability.displacement_mm:.1f} mm): correction {round_}"
            )
            try:
                corrected = self.corrector.correct(
                    self.ctx, plan, report, instability, sample_key=f"{key}-correction-{round_}"
                )
            except LLMAnswerError as err:
                entry["error"] = str(err)
                break
            name = f"correction_{round_:02d}_plan.json"
            write_json_atomic(folder / name, corrected.to_json())
            entry["plan"] = f"candidates/{index:02d}/{name}"
            if corrected == plan:
                entry["note"] = "the corrector returned the plan unchanged"
                break
            checked = check_plan(corrected, self.ctx.blockset)
            plan, report = checked.plan, checked.report
            entry["stable_after"] = is_stable(report)
        result.plan, result.report = plan, report
        if not is_stable(report):
            result.first_unstable = first_unstable(plan)
        write_json_atomic(folder / "plan.json", plan.to_json())
        write_json_atomic(folder / "check.json", report.json_object())
        render = render_plan(plan, settle=True)
        save_png(render, folder / "render.png")
        write_json_atomic(folder / "rating.json", self._rate(result, render, key))
        self.say(
            f"candidate {index}: {'stable' if result.stable else 'unstable'}, "
            f"{len(result.corrections)} correction(s), rating "
            f"{result.rating.rating if result.rating else '-'}"
        )
        return result

    def _rate(self, result: CandidateResult, render: Any, key: str) -> dict[str, Any]:
        if self.rater is None:
            return {"rated": False, "note": OFFLINE_RATING_NOTE}
        try:
            result.rating = self.rater.rate(self.ctx.target, render, sample_key=key)
        except LLMAnswerError as err:
            result.rating_error = str(err)
            return {"rated": False, "error": result.rating_error}
        return {"rated": True, **result.rating.model_dump()}

    def write_summary(
        self,
        results: list[CandidateResult],
        selected: int | None,
        reason: str,
        *,
        blockset: str,
        agent: str,
        model: str | None,
        seed: int,
        corrections: int,
        usage: dict[str, Any] | None,
    ) -> dict[str, Any]:
        """Write ``final_plan.json`` (the selected plan) and ``bloxnet.json``; return the latter."""
        chosen = next((r for r in results if r.index == selected), None)
        final_plan = None
        if chosen is not None and chosen.plan is not None:
            write_json_atomic(self.root / "final_plan.json", chosen.plan.to_json())
            final_plan = "final_plan.json"
        good = bool(chosen and chosen.stable and chosen.report and not chosen.report.missing_blocks)
        summary = {
            "target": self.ctx.target,
            "blockset": blockset,
            "agent": agent,
            "model": model,
            "seed": seed,
            "corrections_allowed": corrections,
            "candidates": [r.summary(f"candidates/{r.index:02d}") for r in results],
            "selected_candidate": selected,
            "selection_reason": reason,
            "final_plan": final_plan,
            "good": good,
            "rating": None if self.rater else OFFLINE_RATING_NOTE,
            "usage": usage,
        }
        write_json_atomic(self.root / "bloxnet.json", summary)
        return summary
