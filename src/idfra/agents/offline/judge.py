"""The offline Judge: the VLM judge's feedback schema, filled from facts (paper §III-B).

It reports what can be measured — missing blocks and what rests on them, geometry
errors and warnings, drift under gravity, blocks the robot left off their pose, the
executor's events, unused block types — and the shape score (``shapes``): how much of
what a good design of the target's archetype has the build has as it stands, saying
plainly that this is a rule-based proxy, not a judgement of looks. Each physical
suggestion starts with a repair verb and names the plan step ("support step 5 (head):
..."), so the offline Replanner can act on it.
"""

from __future__ import annotations

from idfra.agents.base import Context, Feedback, IterationRecord
from idfra.agents.offline.diagnosis import (
    ACTIONS,
    EVENT,
    FELL,
    MISSING,
    MOVED,
    UNSTABLE,
    UNUSED,
    WARNINGS,
    Issue,
    diagnose,
    stood_everywhere,
)
from idfra.agents.offline.moves import free_types
from idfra.agents.offline.scene import GAP_MM
from idfra.agents.offline.shapes import record_shape, shape_spec_for
from idfra.geometry import COM_OUTSIDE_SUPPORT, FLOATING, OUT_OF_WORKSPACE, OVERHANG, OVERLAP
from idfra.reach import UNREACHABLE
from idfra.shape import suggestions as shape_suggestions

RESEMBLANCE_NOT_ASSESSED = (
    "Not assessed: the offline judge has no vision or language model, so it cannot tell "
    "whether the build looks like a {target}. This feedback covers physical facts only."
)
RESEMBLANCE_PROXY = (
    "Not a judgement of looks: no vision or language model saw the build. The shape score "
    "{score:.2f} (0-1) is a rule-based proxy: how many of the parts a {archetype} design has "
    "({parts}) stand in place {where}, rest on what they should, and keep a {target}'s "
    "proportions."
)

_ADVICE = {
    MISSING: "use a free block of similar size instead, or drop it",
    FLOATING: "lower it onto the block or table below it",
    OVERLAP: f"move it clear of its neighbour, leaving a {GAP_MM:g} mm gap",
    OUT_OF_WORKSPACE: "move it inside the build area (|x|, |y| <= 110 mm)",
    OVERHANG: "move it back over its support",
    COM_OUTSIDE_SUPPORT: "move its centre back over its support",
    UNSTABLE: "centre it on its support, or lower it",
    MOVED: f"widen the gap to its neighbours to {GAP_MM:g} mm or more, centre it on its "
    "support, or drop it",
    FELL: "lower it or give it a wider support, or drop it",
    EVENT: "check its placement",
    UNREACHABLE: "build it before the blocks that stand above it, in the check's suggested "
    "order, or move it out of their column",
}


def suggestion(issue: Issue) -> str:
    verb = ACTIONS.get(issue.kind, "check")
    if issue.kind == UNUSED:
        return f"use the {issue.detail} {issue.name} blocks if the design needs more detail"
    label = f" ({issue.name})" if issue.name else ""
    return f"{verb} {issue.step}{label}: {issue.detail}; {_ADVICE.get(issue.kind, 'check it')}"


class OfflineJudge:
    """Rule-based feedback (the ``Judge`` protocol)."""

    def judge(self, ctx: Context, record: IterationRecord) -> Feedback:
        issues = diagnose(record, ctx.blockset)
        missing = [i for i in issues if i.kind == MISSING]
        problems = [i for i in issues if i.kind != UNUSED]
        unused = [i for i in issues if i.kind == UNUSED]
        # an overhang that stood in the check and in the build is a design choice: a note
        if stood_everywhere(record):
            notes = [i for i in problems if i.kind in WARNINGS]
            problems = [i for i in problems if i.kind not in WARNINGS]
        else:
            notes = []
        seen: set[tuple[str, int | None]] = set()
        suggestions = []
        for issue in problems:
            key = (ACTIONS.get(issue.kind, issue.kind), issue.index)
            if key in seen:
                continue
            seen.add(key)
            suggestions.append(suggestion(issue))
        if not problems:
            suggestions.append("keep the structure: it has no missing blocks and no physical issue")
            suggestions.extend(
                f"note {i.step} ({i.name}): {i.detail}, yet it stood in the check"
                + (" and in the build" if record.build is not None else "")
                for i in notes
            )
            suggestions.extend(suggestion(i) for i in unused)
        shape = record_shape(ctx.target, record)
        spec = shape_spec_for(ctx.target)
        extra: dict[str, object] = {}
        if shape is None or spec is None:
            resemblance = RESEMBLANCE_NOT_ASSESSED.format(target=ctx.target)
        else:
            where = "after the robot's build" if record.build is not None else "as planned"
            resemblance = RESEMBLANCE_PROXY.format(
                score=shape.score,
                archetype=spec.archetype,
                parts=", ".join(p.name for p in spec.parts),
                where=where,
                target=ctx.target,
            )
            free = free_types(record.plan, ctx.blockset)
            suggestions.extend(shape_suggestions(shape, spec, ctx.target, free))
            extra = {"shape_score": shape.score, "shape_breakdown": shape.breakdown()}
        return Feedback.model_validate(
            {
                "unavailable_blocks": self._unavailable(ctx, missing),
                "missing_block_impact": self._impact(record, missing),
                "resemblance": resemblance,
                "suggestions": suggestions,
                "issues": [i.to_json() for i in issues],
                "unused_block_types": [f"{i.name}: {i.detail}" for i in unused],
                **extra,
            }
        )

    @staticmethod
    def _unavailable(ctx: Context, missing: list[Issue]) -> str:
        if not missing:
            return "None: every block of the plan exists in the available set."
        listed = "; ".join(
            f"{i.detail.split(' ')[0]} at {i.step} ({i.name or 'unnamed'})" for i in missing
        )
        stock = ", ".join(f"{t.count} x {t.label}" for t in ctx.blockset.types)
        return (
            f"{len(missing)} block(s) are not available: {listed}. The set has {stock}; "
            "use at most that many of each, with these exact dimensions."
        )

    @staticmethod
    def _impact(record: IterationRecord, missing: list[Issue]) -> str:
        if not missing:
            return "No missing blocks."
        lost = {i.index for i in missing}
        resting = []
        for block in record.check.blocks:
            on = [s for s in block.supports if isinstance(s, int) and s in lost]
            if on and block.index not in lost:
                resting.append(
                    f"step {block.index + 1} ({block.name or 'unnamed'}) rests on "
                    + ", ".join(f"step {s + 1}" for s in on)
                )
        if not resting:
            return (
                "Nothing rests on the missing blocks; leaving them out changes the shape "
                "but not the stability of the rest."
            )
        return (
            "Without the missing blocks, what rests on them has no support: "
            + "; ".join(resting)
            + "."
        )
