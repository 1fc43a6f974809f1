"""The offline Replanner's design search: which moves to score, which to check, which wins.

When the latest build stood, the search scores the design moves (``moves``) by the shape
score of the plan they give, rules out those that repeat a placement the lessons saw fail
twice or that the geometry check refuses, checks the best few with physics in build order,
and takes the first buildable one whose placement margin covers the robot's placement error
(``Context.placement_error_mm``), else the buildable one of largest margin. A candidate the
check rejects becomes a lesson.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

from idfra.agents.base import Context, IterationRecord
from idfra.agents.offline.moves import (
    Move,
    add_part,
    change_variant,
    move_part,
    resize_part,
    swap_block,
)
from idfra.blocks import BlockSet
from idfra.check import CheckReport, check_plan, with_margins
from idfra.geometry import resolve_heights
from idfra.lessons import LessonStore, observe, placements
from idfra.plan import AssemblyPlan
from idfra.shape import ShapeScore, ShapeSpec, poses_from_plan, score_shape

# at most this many candidates (best shape score first) are checked with physics
MAX_SEARCH_CHECKS = 4
# a candidate must raise the shape score by more than this to be worth a build
MIN_SHAPE_GAIN = 0.005
Designs = Callable[[], list[tuple[str, AssemblyPlan]]]


def plan_shape(spec: ShapeSpec, plan: AssemblyPlan) -> ShapeScore:
    """The shape a plan has when it is built as planned."""
    return score_shape(spec, poses_from_plan(plan))


def plan_key(plan: AssemblyPlan) -> str:
    """A plan's blocks as one comparable string (heights resolved)."""
    return repr([b.to_json() for b in resolve_heights(plan).blocks])


@dataclass(frozen=True)
class Found:
    """What one search gave: the plan, the move (None: kept), and what it took."""

    plan: AssemblyPlan
    move: Move | None
    checked: int
    rejected: int
    skipped: int


class DesignSearch:
    """The search, with what it remembers within a run (rejected candidates, variants).

    Args:
        lessons: the lessons database, whose repeated failures rule moves out.
        variants: the Designer's compositions for a target and block set (the "change
            variant" move); None leaves that move out.
    """

    def __init__(
        self,
        lessons: LessonStore | None = None,
        variants: Callable[[Context], list[tuple[str, AssemblyPlan]]] | None = None,
    ) -> None:
        self.lessons = lessons
        self.variants = variants
        self.log: list[str] = []
        self._rejected: set[str] = set()  # candidate plans that failed their check this run
        self._variant_cache: dict[tuple[str, str], list[tuple[str, AssemblyPlan]]] = {}

    def _designs(self, ctx: Context) -> Designs:
        def designs() -> list[tuple[str, AssemblyPlan]]:
            if self.variants is None:
                return []
            key = (ctx.target, ctx.blockset.name)
            if key not in self._variant_cache:
                self._variant_cache[key] = self.variants(ctx)
            return self._variant_cache[key]

        return designs

    def _moves(
        self, plan: AssemblyPlan, blockset: BlockSet, spec: ShapeSpec, shape: ShapeScore
    ) -> list[Move]:
        """Every move worth scoring: details to add, parts whose count or proportion is off,
        parts resting on the wrong thing; swaps of the blocks of those parts."""
        out: list[Move] = []
        weak: list[str] = []
        for q in shape.proportions:
            if q.score < 1.0:
                weak += [q.of.split(".")[0], q.per.split(".")[0]]
        for part in shape.parts:
            want = spec.part(part.name)
            if want is None:
                continue
            if want.optional and part.in_place == 0:
                out += add_part(plan, blockset, spec, want)
            if part.in_place < want.count[0] or part.name in weak:
                out += resize_part(plan, blockset, spec, want)
            if part.rests_ok is False:
                out += move_part(plan, spec, want)
        steps = [
            i
            for i, b in enumerate(plan.blocks)
            if (p := spec.part_of(b.name)) is not None and p.name in weak
        ]
        for i in steps:
            out += swap_block(plan, blockset, i)
        return out

    def _allowed(self, move: Move, avoided: set[str]) -> bool:
        if not avoided or not move.changed:
            return True
        keys = placements(move.plan)
        return not any(0 <= i < len(keys) and keys[i].key in avoided for i in move.changed)

    def run(self, ctx: Context, history: list[IterationRecord], spec: ShapeSpec) -> Found:
        """The best buildable candidate that raises the shape score, or the last plan."""
        last = history[-1]
        blockset = ctx.blockset
        current = resolve_heights(last.plan)
        shape = plan_shape(spec, current)
        self.log = [f"start: shape score {shape.score:.3f}"]
        avoided = self.lessons.avoided_placements() if self.lessons is not None else set()
        seen = {plan_key(r.plan) for r in history} | self._rejected
        tried = skipped = rejected = 0
        for stage in ("moves", "variants"):
            if stage == "moves":
                moves = self._moves(current, blockset, spec, shape)
            else:
                moves = change_variant(current, self._designs(ctx))
            scored: list[tuple[float, int, Move]] = []
            for order, move in enumerate(moves):
                if not move.plan.blocks or plan_key(move.plan) in seen:
                    continue
                gain = plan_shape(spec, move.plan).score - shape.score
                if gain <= MIN_SHAPE_GAIN:
                    continue
                if not self._allowed(move, avoided):
                    skipped += 1
                    self.log.append(f"skipped (a lesson): {move.label}")
                    continue
                geometry = check_plan(move.plan, blockset, physics=False).report
                if geometry.missing_blocks or any(b.errors for b in geometry.blocks):
                    continue
                scored.append((gain, -order, move))
                seen.add(plan_key(move.plan))
            scored.sort(key=lambda item: (item[0], item[1]), reverse=True)
            fragile: tuple[float, float, Move] | None = None  # buildable, margin below the error
            for gain, _, move in scored[:MAX_SEARCH_CHECKS]:
                tried += 1
                checked = check_plan(move.plan, blockset)
                report = checked.report
                if report.ok and report.stable_in_order:
                    margin = with_margins(checked, tilt=False).report.placement_margin_mm
                    if margin is None or margin >= ctx.placement_error_mm:
                        return self._found(
                            ctx, last, move, gain, margin, (tried, rejected, skipped)
                        )
                    self.log.append(f"fragile ({margin:.1f} mm margin): {move.label}")
                    if fragile is None or margin > fragile[1]:
                        fragile = (gain, margin, move)
                    continue
                self._rejected.add(plan_key(move.plan))
                rejected += 1
                self.log.append(f"rejected by the check: {move.label}")
                self._learn(ctx, last.index + 1, move, report)
            if fragile is not None:
                gain, margin, move = fragile
                return self._found(ctx, last, move, gain, margin, (tried, rejected, skipped))
        self.log.append("no move improves the shape and stays buildable: kept unchanged")
        return Found(last.plan, None, tried, rejected, skipped)

    def _found(
        self,
        ctx: Context,
        last: IterationRecord,
        move: Move,
        gain: float,
        margin: float | None,
        counts: tuple[int, int, int],
    ) -> Found:
        note = "" if margin is None else f", placement margin {margin:.1f} mm"
        self.log.append(f"{move.label}: shape score +{gain:.3f}{note}")
        plan = move.plan.model_copy(update={"target": last.plan.target or ctx.target})
        return Found(plan, move, *counts)

    def _learn(self, ctx: Context, index: int, move: Move, report: CheckReport) -> None:
        """A candidate the check found unstable: its moved blocks' drifts are lessons."""
        if self.lessons is None:
            return
        run = ctx.work_dir.name if ctx.work_dir is not None else ""
        seen = observe(
            move.plan,
            ctx.blockset,
            run=run,
            iteration=index,
            drifts_mm=[b.displacement_mm for b in report.blocks],
        )
        self.lessons.record(o for o in seen if o.evidence.block in move.changed)
