"""The offline Replanner: repairs when the build failed, a design search when it stood.

Paper §III-C re-plans from the Judge's feedback. Without a model:

- when the latest iteration has a physical problem, the repairs are geometric:
  substitute unavailable blocks (or drop them), re-seat floating blocks on their
  supports, move overhanging or toppled blocks back over their supports, separate blocks
  that touch or interpenetrate, lower what is too tall, drop what cannot be built. Every
  candidate is checked with ``check_plan`` and ranked by the physical score (among plans
  that stand, larger placement margins first, up to the robot's placement error).
- when it stood everywhere, the Replanner searches the design moves (``moves``): add a
  part from unused blocks, swap, resize, move along a support, change variant. The
  candidates that raise the shape score are checked (geometry, then physics in build
  order) best first, and the first buildable one whose placement margin covers the robot's
  placement error is taken (else the buildable one of largest margin). A move whose changed blocks
  repeat a placement the lessons saw fail twice or more is not tried.

The result never scores worse than the plan it started from (which is returned unchanged
when nothing improves it). What was taken is kept per iteration in ``extras_for``.
"""

from __future__ import annotations

import re
from collections.abc import Callable
from dataclasses import dataclass
from functools import partial

from idfra.agents.base import Context, IterationRecord
from idfra.agents.offline.diagnosis import (
    EVENT,
    FELL,
    MISSING,
    MOVED,
    UNSTABLE,
    UNUSED,
    WARNINGS,
    Issue,
    diagnose,
    parse_suggestion,
    stood_everywhere,
)
from idfra.agents.offline.repairs import (
    bottom_up,
    dependents,
    drop,
    drop_missing,
    drop_with_dependents,
    into_build_area,
    lower_top,
    recentre_on_support,
    separate,
    snap,
    substitute_missing,
)
from idfra.agents.offline.score import PhysicalScore, score_check, score_record
from idfra.agents.offline.search import DesignSearch, plan_key, plan_shape
from idfra.agents.offline.shapes import shape_spec_for
from idfra.blocks import BlockSet
from idfra.check import CheckReport, PlanCheck, check_plan, with_margins
from idfra.geometry import FLOATING, OUT_OF_WORKSPACE, OVERLAP, resolve_heights
from idfra.lessons import LessonStore
from idfra.plan import AssemblyPlan
from idfra.reach import UNREACHABLE, order_for_reach

# rounds of repair within one replan call (each round repairs the best plan of the last)
MAX_ROUNDS = 3
# at most this many candidates are checked per round
MAX_CANDIDATES_PER_ROUND = 24
# of a round's candidates that tie for the best score, at most this many get their (costly)
# placement margins measured to break the tie
MAX_MARGIN_CHECKS_PER_ROUND = 4
ROBOT_KINDS = {MOVED, FELL, EVENT}


@dataclass(frozen=True)
class Candidate:
    label: str
    plan: AssemblyPlan
    report: CheckReport
    score: PhysicalScore


def _issues_of(record: IterationRecord, blockset: BlockSet) -> list[Issue]:
    """The feedback's issues when the offline Judge wrote it, else diagnosed afresh;
    plus the steps named by suggestions a Judge worded as "<verb> step N"."""
    issues: list[Issue] = []
    feedback = record.feedback
    raw = getattr(feedback, "issues", None) if feedback is not None else None
    if isinstance(raw, list) and raw:
        for item in raw:
            try:
                issues.append(Issue(**item))
            except TypeError:
                continue
    else:
        issues = diagnose(record, blockset)
    named = {i.index for i in issues}
    for text in feedback.suggestions if feedback is not None else []:
        parsed = parse_suggestion(text)
        if parsed and parsed[1] not in named and 0 <= parsed[1] < len(record.plan.blocks):
            issues.append(Issue(UNSTABLE, parsed[1], record.plan.blocks[parsed[1]].name, text))
    # an overhang that stood everywhere is a design choice, not something to repair
    ignore = {UNUSED} | (WARNINGS if stood_everywhere(record) else set())
    return [i for i in issues if i.kind not in ignore]


def _times_flagged(history: list[IterationRecord], name: str) -> int:
    """How many earlier iterations the robot already failed a block of this name."""
    count = 0
    for record in history[:-1]:
        if record.build is None:
            continue
        for outcome in record.build.blocks:
            if outcome.name == name and not outcome.ok:
                count += 1
                break
    return count


class OfflineReplanner:
    """Rule-based repairs and design search (the ``Replanner`` protocol).

    Args:
        lessons, variants: as for ``DesignSearch``, which the Replanner runs after a build
            that stood.
    """

    def __init__(
        self,
        lessons: LessonStore | None = None,
        variants: Callable[[Context], list[tuple[str, AssemblyPlan]]] | None = None,
    ) -> None:
        self.log: list[str] = []  # what the last replan tried and chose, for notes and tests
        self.search = DesignSearch(lessons, variants)  # holds the lessons and the variants
        self._extras: dict[int, dict[str, object]] = {}

    def extras_for(self, index: int) -> dict[str, object]:
        """What iteration ``index``'s record keeps: the move taken and the shape scores."""
        return dict(self._extras.get(index, {}))

    def replan(self, ctx: Context, history: list[IterationRecord]) -> AssemblyPlan:
        if not history:
            raise ValueError("the replanner needs at least one previous iteration")
        last = history[-1]
        index = last.index + 1
        spec = shape_spec_for(ctx.target)
        before = plan_shape(spec, last.plan).score if spec is not None else None
        if spec is not None and stood_everywhere(last) and last.check.stable is True:
            found = self.search.run(ctx, history, spec)
            self.log = self.search.log
            self._extras[index] = {
                "move": found.move.to_json() if found.move else None,
                "shape_score_before": before,
                "shape_score_after": plan_shape(spec, found.plan).score,
                "candidates_checked": found.checked,
                "candidates_rejected": found.rejected,
                "skipped_by_lessons": found.skipped,
            }
            return found.plan
        plan = self._repair(ctx, history)
        changed = plan_key(plan) != plan_key(last.plan)
        self._extras[index] = {
            "move": {"kind": "repair", "label": self.log[-1], "changed_steps": []}
            if changed
            else None,
            "shape_score_before": before,
            "shape_score_after": plan_shape(spec, plan).score if spec is not None else None,
        }
        return plan

    # --- repairs -------------------------------------------------------------------------
    def _repair(self, ctx: Context, history: list[IterationRecord]) -> AssemblyPlan:
        last = history[-1]
        blockset = ctx.blockset
        error = ctx.placement_error_mm
        start_score = score_record(last, predict=True, placement_error_mm=error)
        self.log = [f"start: {start_score.describe()}"]
        issues = _issues_of(last, blockset)
        current = resolve_heights(last.plan)
        current_report = last.check
        current_score = start_score
        best: Candidate | None = None
        for round_ in range(MAX_ROUNDS):
            margin_checks = 0
            escalate = {
                i.index
                for i in issues
                if i.kind in ROBOT_KINDS
                and i.index is not None
                and _times_flagged(history, i.name) > 0
            }
            tried = self._candidates(current, issues, blockset, escalate)
            round_best: Candidate | None = None
            checked_plans: list[tuple[str, AssemblyPlan, PlanCheck, PhysicalScore]] = []
            for label, make in tried[:MAX_CANDIDATES_PER_ROUND]:
                try:
                    plan = make()
                except (IndexError, ValueError):
                    continue
                if not plan.blocks or _same(plan, current):
                    continue
                checked = check_plan(plan, blockset)
                checked_plans.append((label, plan, checked, score_check(checked.report)))
            if checked_plans:
                top = max(score for *_, score in checked_plans)
            for label, plan, checked, score in checked_plans:
                stands = checked.report.ok and checked.report.stable_in_order
                if score == top and stands and margin_checks < MAX_MARGIN_CHECKS_PER_ROUND:
                    margin_checks += 1  # margins rank only the best plans that stand
                    checked = with_margins(checked, tilt=False)
                report = checked.report
                score = score_check(report, placement_error_mm=error)
                if round_best is None or score > round_best.score:
                    round_best = Candidate(label, plan, report, score)
            if round_best is None or round_best.score <= current_score:
                break
            self.log.append(
                f"round {round_ + 1}: {round_best.label} -> {round_best.score.describe()}"
            )
            best = round_best
            current, current_report, current_score = best.plan, best.report, best.score
            if current_report.ok and current_report.stable_in_order:
                break
            issues = diagnose(
                IterationRecord(index=last.index, plan=current, check=current_report, build=None),
                blockset,
            )
            issues = [i for i in issues if i.kind != UNUSED]
        if best is None or best.score <= start_score:
            self.log.append("no repair improves the plan: kept unchanged")
            return last.plan
        return best.plan.model_copy(update={"target": last.plan.target or ctx.target})

    def _candidates(
        self,
        plan: AssemblyPlan,
        issues: list[Issue],
        blockset: BlockSet,
        escalate: set[int],
    ) -> list[tuple[str, Callable[[], AssemblyPlan]]]:
        kinds = {i.kind for i in issues}
        steps = sorted(
            {i.index for i in issues if i.index is not None and i.index < len(plan.blocks)}
        )
        out: list[tuple[str, Callable[[], AssemblyPlan]]] = []

        def full_repair() -> AssemblyPlan:
            fixed = substitute_missing(plan, blockset) if MISSING in kinds else snap(plan)
            fixed = bottom_up(fixed)
            for _ in range(2):
                check = check_plan(fixed, blockset, physics=False).report
                for b in check.blocks:
                    if WARNINGS.intersection(b.warnings):
                        fixed = recentre_on_support(fixed, b.index)
                check = check_plan(fixed, blockset, physics=False).report
                for b in check.blocks:
                    if OVERLAP in b.errors:
                        fixed = separate(fixed, b.index)
            return fixed

        if MISSING in kinds:
            out.append(("substitute missing blocks", lambda: substitute_missing(plan, blockset)))
            out.append(("drop missing blocks", lambda: drop_missing(plan, blockset)))
        if UNREACHABLE in kinds:
            out.append(("build in a reachable order", lambda: order_for_reach(plan)[0]))
        out.append(("repair all", full_repair))
        if FLOATING in kinds or OVERLAP in kinds:
            out.append(("re-seat on supports", lambda: snap(plan)))
            out.append(("build bottom-up", lambda: bottom_up(plan)))
        if OUT_OF_WORKSPACE in kinds:
            out.append(("move into the build area", lambda: into_build_area(plan)))
        robot_only = {i.index for i in issues if i.index is not None and i.kind in ROBOT_KINDS} - {
            i.index for i in issues if i.kind not in ROBOT_KINDS
        }
        culprits = sorted(
            {c for i in issues if i.kind in ROBOT_KINDS for c in _culprits(i.detail)} - set(steps)
        )
        for i in steps + [c for c in culprits if c < len(plan.blocks)]:
            holds_others = bool(dependents(plan, i))
            if i in escalate:
                out.append((f"drop step {i + 1}", partial(drop, plan, [i])))
                out.append((f"drop step {i + 1} and above", partial(drop_with_dependents, plan, i)))
                continue
            out.append((f"support step {i + 1}", partial(recentre_on_support, plan, i)))
            out.append((f"separate step {i + 1}", partial(separate, plan, i)))
            # a block the robot merely knocked (the plan itself is sound) is not dropped
            # while it holds others up: the next build starts from a new spawn layout
            if i in robot_only and holds_others:
                continue
            out.append((f"drop step {i + 1}", partial(drop, plan, [i])))
            if not (i in robot_only or i in culprits):
                out.append((f"drop step {i + 1} and above", partial(drop_with_dependents, plan, i)))
        if any(i.kind not in ROBOT_KINDS for i in issues) or escalate:
            out.append(("lower the top", lambda: lower_top(plan)))
        return out


_CULPRIT = re.compile(r"(?:building block|while block) (\d+)")


def _culprits(detail: str) -> list[int]:
    """Plan indices the executor names as being built when something was knocked."""
    return [int(m) for m in _CULPRIT.findall(detail)]


def _same(a: AssemblyPlan, b: AssemblyPlan) -> bool:
    return [x.to_json() for x in a.blocks] == [y.to_json() for y in b.blocks]
