"""The offline Designer: an archetype chosen from the target name, checked, simplified.

Paper §III-A asks the initial design for a plan the robot can build; without a model we
compose one from a parametric archetype (``archetypes``) chosen by the keyword table
(``keywords``), validate it with ``check_plan`` (no missing blocks, no geometry errors,
stable, and stable at every step of the build order), and fall back to simpler
compositions until one passes. A single block on the table is the last resort.
"""

from __future__ import annotations

import contextlib
import hashlib
from dataclasses import dataclass

from idfra.agents.base import Context
from idfra.agents.offline.archetypes import ARCHETYPES, FALLBACKS, Builder
from idfra.agents.offline.compose import fill_ground
from idfra.agents.offline.keywords import FALLBACK, match
from idfra.agents.offline.scene import Scene, Unbuildable
from idfra.blocks import BlockSet
from idfra.check import PlanCheck, check_plan
from idfra.lessons import LessonStore, placements
from idfra.plan import AssemblyPlan
from idfra.reach import reorder

# A design uses at least this many blocks when the set has them (a recognisable minimum).
MIN_BLOCKS = 5
# How many trailing ornaments a failing composition may shed before the next one is tried.
MAX_TRIMS = 4


def buildable(result: PlanCheck) -> bool:
    """No missing blocks, no geometry errors, stable as a whole and at every build step."""
    report = result.report
    return bool(report.ok and report.stable_in_order is not False)


@dataclass(frozen=True)
class Attempt:
    label: str
    plan: AssemblyPlan
    valid: bool


def _compose(builder: Builder, variant: int, target: str, blockset: BlockSet) -> Scene:
    scene = Scene(blockset, target)
    # what was placed before a failure is still a structure, built bottom-up
    with contextlib.suppress(Unbuildable):
        builder(scene, variant)
    return scene


class OfflineDesigner:
    """Rule-based initial design (the ``Designer`` protocol).

    Args:
        seed: picks the variant to start from.
        lessons: a composition that repeats a placement the lessons saw fail at least
            twice is treated as invalid (its ornaments are shed, or the next is tried).
    """

    def __init__(self, seed: int = 0, lessons: LessonStore | None = None) -> None:
        self.seed = seed
        self.lessons = lessons
        self._avoided: set[str] = set()
        self.attempts: list[Attempt] = []  # the last design's tries, for notes and tests

    def candidates(self, target: str) -> list[tuple[str, Builder, int]]:
        """Compositions to try, the archetype's variants first, then simpler ones."""
        arche, _ = match(target)
        archetype = ARCHETYPES[arche]
        builder, variants = archetype.build, archetype.variants
        order = list(range(variants))
        if arche == FALLBACK:
            # unknown names: the seed and the name pick where to start (no global randomness)
            digest = hashlib.sha256(f"{self.seed}:{target}".encode()).digest()
            shift = digest[0] % variants
        else:
            shift = self.seed % variants  # seed 0: the archetype's first variant
        order = order[shift:] + order[:shift]
        tries = [(f"{arche}/{v}", builder, v) for v in order]
        tries += [(label, b, 0) for label, b in FALLBACKS if label != arche]
        return tries

    def design(self, ctx: Context) -> AssemblyPlan:
        return self.design_for(ctx.target, ctx.blockset)

    def design_for(self, target: str, blockset: BlockSet) -> AssemblyPlan:
        want = min(MIN_BLOCKS, blockset.total_blocks)
        self.attempts = []
        self._avoided = self.lessons.avoided_placements() if self.lessons is not None else set()
        best: AssemblyPlan | None = None
        for label, builder, variant in self.candidates(target):
            scene = _compose(builder, variant, target, blockset)
            if not scene.placed:
                continue  # its core could not be built: a simpler composition next
            if len(scene.placed) < want:
                fill_ground(scene, want)
            found = self._first_valid(label, scene)
            if found is None:
                continue
            if len(found.blocks) >= want:
                return found
            if best is None or len(found.blocks) > len(best.blocks):
                best = found
        if best is not None:
            return best
        return AssemblyPlan(target=target, blocks=[])

    def _first_valid(self, label: str, scene: Scene) -> AssemblyPlan | None:
        """The scene's plan, or the longest valid prefix of it (ornaments shed from the end)."""
        plan = scene.plan()
        for trim in range(min(MAX_TRIMS, max(0, len(plan.blocks) - 1)) + 1):
            candidate = plan.model_copy(update={"blocks": plan.blocks[: len(plan.blocks) - trim]})
            if not candidate.blocks:
                break
            found = None
            if not self._repeats_a_lesson(candidate):
                found = self._buildable_order(candidate, scene.blockset)
            valid = found is not None
            self.attempts.append(Attempt(f"{label}-{trim}" if trim else label, candidate, valid))
            if found is not None:
                return found
        return None

    @staticmethod
    def _buildable_order(plan: AssemblyPlan, blockset: BlockSet) -> AssemblyPlan | None:
        """The plan if it is buildable as composed, else in the reachable order the check
        suggests if that is buildable (the Order stage: a block under one placed before it
        goes ahead of it), else None."""
        result = check_plan(plan, blockset)
        if buildable(result):
            return plan
        order = result.report.suggested_order
        if order is None:
            return None
        ordered = reorder(result.plan, order)
        return ordered if buildable(check_plan(ordered, blockset)) else None

    def _repeats_a_lesson(self, plan: AssemblyPlan) -> bool:
        if not self._avoided:
            return False
        return any(p.key in self._avoided for p in placements(plan))
