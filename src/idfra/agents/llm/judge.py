"""The Judge (paper §III-B, self-verification): a VLM assesses what the robot built.

It is given the target, the available blocks, the missing blocks (named as the inventory names
them, each tied to its plan step), the plan without semantic names and colours, and the
build's keyframes as separate images: one after each placement, sampled evenly up to a cap
(the last placement always kept), then the final views. The original sent one animated GIF,
of which the API reads a single frame. With ``build_facts`` (the default) it also reads the
simulator's measurements of the build; without, it is the paper's image-only Judge.
"""

from __future__ import annotations

import json
import re
from collections.abc import Sequence
from pathlib import Path
from typing import Any, TypeVar

from idfra.agents.base import BuildSummary, Context, Feedback, IterationRecord
from idfra.agents.llm.history import compact_block, missing_with_steps, number
from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.agents.llm.schemas import FeedbackAnswer
from idfra.config import (
    CHECK_TOL_MM,
    CHECK_TOL_RAD,
    DEFAULT_PLACEMENT_ERROR_MM,
    JUDGE_MAX_KEYFRAMES,
    PLACE_TOL_MM,
    PLACE_TOL_RAD,
    TEMPERATURES,
    ImageDetail,
)
from idfra.geometry import resolve_heights
from idfra.llm import LLMClient, image_part, system_message, text_part
from idfra.llm.messages import Message
from idfra.outcome import Event, Keyframe
from idfra.plan import AssemblyPlan
from idfra.robustness import joint_failure

DEFAULT_MAX_KEYFRAMES = JUDGE_MAX_KEYFRAMES
MAX_EVENTS = 20  # events quoted to the Judge; a long build's tail is summarised by count

T = TypeVar("T")


def sample_evenly(items: Sequence[T], cap: int) -> list[T]:
    """At most ``cap`` items spread evenly over ``items``, always keeping the last one."""
    n = len(items)
    if cap <= 0 or n == 0:
        return []
    if n <= cap:
        return list(items)
    if cap == 1:
        return [items[-1]]
    picks = sorted({round(i * (n - 1) / (cap - 1)) for i in range(cap)})
    return [items[i] for i in picks]


def split_keyframes(build: BuildSummary) -> tuple[list[Keyframe], list[Path]]:
    """(one keyframe per placement, the final frame and views) of a build."""
    placements = [k for k in build.keyframes if k.kind == "placement"]
    finals = [k.path for k in build.keyframes if k.kind != "placement"]
    return placements, finals


def _scrub(value: Any, names: dict[str, int]) -> Any:
    """A value with every semantic block name replaced by its plan step."""
    if isinstance(value, str):
        return _scrub_text(value, names)
    if isinstance(value, dict):
        return {k: _scrub(v, names) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_scrub(v, names) for v in value]
    return value


def _scrub_text(text: str, names: dict[str, int]) -> str:
    for name in sorted(names, key=len, reverse=True):
        text = re.sub(rf"(?<!\w){re.escape(name)}(?!\w)", f"step {names[name]}", text)
    return text


def semantic_names(plan: AssemblyPlan) -> dict[str, int]:
    """Each non-empty block name with its first 1-based plan step."""
    names: dict[str, int] = {}
    for i, block in enumerate(plan.blocks):
        if block.name.strip() and block.name not in names:
            names[block.name] = i + 1
    return names


def statics_facts(record: IterationRecord, placement_error_mm: float) -> list[str]:
    """What rigid-block statics says of the plan: its margins, or the joints that open."""
    check = record.check
    if check.equilibrium is None:
        return []
    if not check.equilibrium:
        _, words, _ = joint_failure(resolve_heights(record.plan), "step", 1)
        told = "; ".join(words) if words else "no equilibrium exists"
        return [f"- Statics of the plan (rigid blocks with friction): it cannot stand: {told}."]
    line = "- Statics of the plan (rigid blocks with friction): it can stand"
    if check.tilt_margin_deg is not None:
        line += f"; it holds on a table tilted up to {check.tilt_margin_deg:.1f}°"
    margins = [
        (b.placement_margin_mm, b.index) for b in check.blocks if b.placement_margin_mm is not None
    ]
    if margins:
        margin, index = min(margins)
        fragile = "less than" if margin < placement_error_mm else "more than"
        line += (
            f"; the most sensitive placement is step {index + 1}: misplaced by "
            f"{number(margin)} mm it falls, {fragile} the robot's placement error of "
            f"{placement_error_mm:g} mm"
        )
    return [line + "."]


def build_facts_text(
    record: IterationRecord, placement_error_mm: float = DEFAULT_PLACEMENT_ERROR_MM
) -> str:
    """What the simulator measured, as short lines, with no semantic names."""
    lines: list[str] = []
    build = record.build
    if build is not None:
        verdict = "completed" if build.success else "failed"
        lines.append(
            f"- Robot build {verdict}: {build.blocks_correct} of {build.blocks_total} placed "
            f"blocks ended within {PLACE_TOL_MM:g} mm and {PLACE_TOL_RAD:g} rad of their "
            "planned pose."
        )
        in_place = [str(o.index + 1) for o in build.blocks if o.ok]
        if in_place:
            lines.append(f"- In place: steps {', '.join(in_place)}.")
        for outcome in build.blocks:
            if outcome.ok or outcome.instance is None:  # a missing block was never placed
                continue
            if outcome.error_mm is None or outcome.orientation_error_rad is None:
                continue  # never built: nothing was measured
            label = f" ({outcome.instance})" if outcome.instance else ""
            lines.append(
                f"- Moved or fell: step {outcome.index + 1}{label} ended "
                f"{number(outcome.error_mm)} mm and {outcome.orientation_error_rad:.2f} rad "
                "from its planned pose."
            )
        lines += [f"- Event: {_event_text(event)}" for event in build.events[:MAX_EVENTS]]
        if len(build.events) > MAX_EVENTS:
            lines.append(f"- ... and {len(build.events) - MAX_EVENTS} more events.")
    else:
        lines.append("- The robot did not build this plan.")
    check = record.check
    if check.stable is not None:
        moved = [str(b.index + 1) for b in check.blocks if b.left_its_place]
        state = "stands" if check.stable else "does not stand"
        line = (
            "- Physics check of the plan itself (every block spawned at its planned pose, "
            f"then released under gravity): it {state}"
        )
        if check.max_displacement_mm is not None:
            line += f"; the largest displacement was {number(check.max_displacement_mm)} mm"
        if moved:
            line += (
                f"; steps {', '.join(moved)} moved more than {CHECK_TOL_MM:g} mm or turned "
                f"more than {CHECK_TOL_RAD:g} rad"
            )
        lines.append(line + ".")
    if check.unreachable:
        steps = ", ".join(str(i + 1) for i in check.unreachable)
        line = (
            f"- Reachability check: steps {steps} cannot be lowered straight down in the "
            "planned order (a block placed earlier stands in their way)"
        )
        if check.suggested_order is not None:
            order = ", ".join(str(i + 1) for i in check.suggested_order)
            line += f"; the steps in the order {order} are reachable and stand at every step"
        lines.append(line + ".")
    lines += statics_facts(record, placement_error_mm)
    return _scrub_text("\n".join(lines), semantic_names(record.plan))


class LLMJudge:
    """Judge over a VLM, at the paper's temperature (0.4)."""

    def __init__(
        self,
        client: LLMClient,
        *,
        build_facts: bool = True,
        image_detail: ImageDetail = "auto",
        max_keyframes: int = DEFAULT_MAX_KEYFRAMES,
        temperature: float = TEMPERATURES.judge,
    ) -> None:
        self.client = client
        self.build_facts = build_facts
        self.image_detail = image_detail
        self.max_keyframes = max_keyframes
        self.temperature = temperature

    def messages(self, ctx: Context, record: IterationRecord) -> list[Message]:
        """The Judge's request: one system and one user message (text, then labelled images)."""
        placements: list[Keyframe] = []
        finals: list[Path] = []
        if record.build is not None:
            placements, finals = split_keyframes(record.build)
        shown = sample_evenly(range(len(placements)), self.max_keyframes)
        images: list[tuple[str, Path]] = []
        for k in shown:
            keyframe = placements[k]
            assert keyframe.block_index is not None  # a placement names its block
            label = f"After placement {k + 1} of {len(placements)}"
            images.append((f"{label} (plan step {keyframe.block_index + 1}):", keyframe.path))
        for i, frame in enumerate(finals):
            images.append((f"Final view {i + 1} of {len(finals)}, the finished build:", frame))
        text = render_prompt(
            "judge_user",
            target=ctx.target,
            available_blocks=available_blocks_json(ctx.blockset),
            plan_json=_plan_lines(record.plan),
            missing=missing_with_steps(record.plan, ctx.blockset),
            image_summary=_image_summary(len(placements), len(shown), len(finals)),
            build_facts=build_facts_text(record, ctx.placement_error_mm)
            if self.build_facts
            else "",
        )
        content: list[dict[str, Any]] = [text_part(text)]
        for label, frame in images:
            content.append(text_part(label))
            content.append(image_part(frame, detail=self.image_detail))
        return [
            system_message(render_prompt("judge_system")),
            {"role": "user", "content": content},
        ]

    def judge(self, ctx: Context, record: IterationRecord) -> Feedback:
        answer, _ = self.client.ask_json(
            self.messages(ctx, record),
            FeedbackAnswer,
            stage="judge",
            temperature=self.temperature,
            sample_key=f"judge-{record.index}",
        )
        return answer.feedback()


def _event_text(event: Event) -> str:
    """An executor event (type, block = plan index, sim_time, detail) as one phrase."""
    text = event.type.replace("_", " ")
    if event.block is not None:
        text += f" at step {event.block + 1}"
    text += f" (t = {event.sim_time} s)"
    if event.detail:
        text += f": {event.detail}"
    return text


def _plan_lines(plan: AssemblyPlan) -> str:
    """The plan without names and colours, one step per line."""
    steps = [compact_block(i + 1, b, semantics=False) for i, b in enumerate(plan.blocks)]
    return "[\n" + ",\n".join(f"  {json.dumps(s)}" for s in steps) + "\n]"


def _image_summary(placements: int, shown: int, finals: int) -> str:
    if placements == 0 and finals == 0:
        return "none are available for this build; judge from the plan and the facts given."
    parts = []
    if placements:
        if shown == placements:
            parts.append(f"{shown} keyframes, one after each placement")
        else:
            parts.append(
                f"{shown} keyframes taken after placements spread evenly over all "
                f"{placements} (the last placement always shown)"
            )
    if finals:
        parts.append(f"{finals} final view{'s' if finals != 1 else ''} of the finished build")
    return ", then ".join(parts) + ", each labelled."
