"""The Selector (paper §III-B, Selector module): the final design among all iterations.

Plans with missing blocks are out; a stable plan beats an unstable one without a model call,
and so does a stable plan whose placement margin covers the robot's placement error
(``Context.placement_error_mm``) one whose margin does not (below it, the larger margin wins);
among equals a pairwise knockout on the two renders (each plan spawned under gravity), asked
in both orders (A/B swapped) against position bias. Two answers that disagree are a tie, and
a tie goes to the later iteration (designs generally improve). Bracket: rounds over the
candidates in iteration order, (1st, 2nd), (3rd, 4th), ...; an odd one out advances. The asks
of a round do not depend on each other: given a `SideBySide`, they go to the server at once.
"""

from __future__ import annotations

import tempfile
from pathlib import Path
from typing import Any

from idfra.agents.base import Context, IterationRecord, Selection
from idfra.agents.llm.prompts import render_prompt
from idfra.agents.llm.schemas import WinnerAnswer
from idfra.agents.llm.side_by_side import ONE_AT_A_TIME, SideBySide
from idfra.config import TEMPERATURES, ImageDetail
from idfra.errors import LLMError
from idfra.llm import LLMClient, image_part, system_message, text_part
from idfra.llm.messages import Message
from idfra.render import render_plan, save_png

SELECTOR_RENDER_DIR = "selector"


def is_stable(record: IterationRecord) -> bool:
    return record.check.stable is True


class LLMSelector:
    """Selector over a VLM, at temperature 0."""

    def __init__(
        self,
        client: LLMClient,
        *,
        image_detail: ImageDetail = "auto",
        temperature: float = TEMPERATURES.selector,
        side_by_side: SideBySide = ONE_AT_A_TIME,
    ) -> None:
        """Args:
        side_by_side: how many of a round's asks go to the server at once.
        """
        self.client = client
        self.image_detail = image_detail
        self.temperature = temperature
        self.side_by_side = side_by_side

    def select(self, ctx: Context, history: list[IterationRecord]) -> Selection:
        if not history:
            raise ValueError("nothing to select from: the run has no iterations")
        complete = [r for r in history if not r.check.missing_blocks]
        if not complete:
            best = min(
                history,
                key=lambda r: (len(r.check.missing_blocks), not is_stable(r), -r.index),
            )
            return Selection(
                iteration=best.index,
                reason=(
                    "every plan asks for missing blocks; chose the one with the fewest "
                    f"({len(best.check.missing_blocks)}), then stable, then the later one"
                ),
            )
        notes = []
        dropped = [r.index for r in history if r.check.missing_blocks]
        if dropped:
            notes.append(f"iterations {_listed(dropped)} disqualified for missing blocks")
        stable = [r for r in complete if is_stable(r)]
        candidates = stable or complete
        if stable and len(stable) < len(complete):
            beaten = [r.index for r in complete if not is_stable(r)]
            notes.append(f"iterations {_listed(beaten)} unstable, out without a model call")
        if len(stable) > 1:
            candidates = _most_robust(stable, ctx.placement_error_mm, notes)
        if len(candidates) == 1:
            notes.append(f"iteration {candidates[0].index} is the only candidate left")
            return Selection(iteration=candidates[0].index, reason="; ".join(notes))
        bracket: list[dict[str, Any]] = []
        with tempfile.TemporaryDirectory() as scratch:
            renders = {r.index: self._render(ctx, r, Path(scratch)) for r in candidates}
            field = sorted(candidates, key=lambda r: r.index)
            round_no = 0
            while len(field) > 1:
                round_no += 1
                pairs = list(zip(field[0::2], field[1::2], strict=False))
                # every ask of the round is independent of the others: asked side by side
                orders = [o for a, b in pairs for o in ((a.index, b.index), (b.index, a.index))]
                answers = self.side_by_side.map(
                    lambda order: self._ask(ctx, order[0], order[1], renders), orders
                )
                winners = []
                for k, (a, b) in enumerate(pairs):
                    match = _match(a.index, b.index, answers[2 * k], answers[2 * k + 1])
                    match["round"] = round_no
                    bracket.append(match)
                    winners.append(a if match["winner"] == a.index else b)
                if len(field) % 2:
                    winners.append(field[-1])  # a bye
                field = winners
        winner = field[0].index
        notes.append(
            f"iteration {winner} won a knockout of {len(candidates)} "
            f"{'stable ' if stable else ''}candidates ({len(bracket)} matches)"
        )
        return Selection(iteration=winner, reason="; ".join(notes), bracket=bracket)

    def _render(self, ctx: Context, record: IterationRecord, scratch: Path) -> Path:
        """The record's render after settling, or a new one (into the work dir if there is one)."""
        if record.render is not None and Path(record.render).is_file():
            return Path(record.render)
        folder = Path(ctx.work_dir) / SELECTOR_RENDER_DIR if ctx.work_dir else scratch
        path = folder / f"render_{record.index:02d}.png"
        if not path.is_file():
            save_png(render_plan(record.plan, settle=True), path)
        return path

    def messages(self, ctx: Context, image_a: Path, image_b: Path) -> list[Message]:
        content = [
            text_part(render_prompt("select_user", target=ctx.target)),
            text_part("Image A:"),
            image_part(image_a, detail=self.image_detail),
            text_part("Image B:"),
            image_part(image_b, detail=self.image_detail),
        ]
        return [
            system_message(render_prompt("select_system")),
            {"role": "user", "content": content},
        ]

    def _ask(
        self, ctx: Context, first: int, second: int, renders: dict[int, Path]
    ) -> dict[str, Any]:
        """One order of a match: ``first`` shown as A, ``second`` as B."""
        try:
            answer, _ = self.client.ask_json(
                self.messages(ctx, renders[first], renders[second]),
                WinnerAnswer,
                stage="select",
                temperature=self.temperature,
                sample_key=f"select-{first}-{second}",
            )
        except LLMError as err:  # one failed call makes the match a tie, not a failed run
            return {"A": first, "B": second, "answer": None, "winner": None, "error": str(err)}
        chosen = first if answer.winner == "A" else second
        return {
            "A": first,
            "B": second,
            "answer": answer.winner,
            "winner": chosen,
            "reason": answer.reason,
        }


def _match(a: int, b: int, first: dict[str, Any], second: dict[str, Any]) -> dict[str, Any]:
    """Iterations ``a`` < ``b`` compared in both orders (``first``: ``a`` shown as A);
    disagreement is a tie (the later wins)."""
    answers = [first, second]
    picks = {ans["winner"] for ans in answers}
    if len(picks) == 1 and None not in picks:
        winner = answers[0]["winner"]
        reason = f"both orders chose iteration {winner}"
    else:
        winner = max(a, b)
        reason = f"the two orders disagreed: a tie, the later iteration {winner} wins"
    return {"iterations": [a, b], "answers": answers, "winner": winner, "reason": reason}


def _most_robust(
    records: list[IterationRecord], error_mm: float, notes: list[str]
) -> list[IterationRecord]:
    """The records whose placement margin, capped at the robot's error, is the largest."""
    capped = {r.index: min(max(r.check.placement_margin_mm or 0.0, 0.0), error_mm) for r in records}
    best = max(capped.values())
    kept = [r for r in records if capped[r.index] == best]
    if len(kept) < len(records):
        fragile = [r.index for r in records if capped[r.index] < best]
        notes.append(
            f"iterations {_listed(fragile)} have smaller placement margins than "
            f"{min(best, error_mm):.1f} mm (robot placement error {error_mm:g} mm), "
            "out without a model call"
        )
    return kept


def _listed(indices: list[int]) -> str:
    return ", ".join(str(i) for i in indices)
