"""Blox-Net's correction of an unstable design (reference §2.4).

LLM: a fresh conversation with the plan (x, y, yaw), which block fell and how far in x, y
and z (the release reports x and y only), and two side views of the plan with that block
red and the rest white; the answer is a corrected positions plan, lowered onto its
supports like the initial design. Offline: the offline Replanner's geometric repairs on a
synthetic iteration that has the check but no build.
"""

from __future__ import annotations

import json
import math

from idfra.agents.base import Context, IterationRecord
from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.agents.llm.schemas import PlanAnswer
from idfra.agents.offline import OfflineReplanner
from idfra.baseline.stability import Instability
from idfra.check import CheckReport
from idfra.config import BLOXNET_CORRECTION_TEMPERATURE, ImageDetail
from idfra.geometry import resolve_heights
from idfra.llm import LLMClient, system_message, user_message
from idfra.plan import AssemblyPlan
from idfra.render import render_plan

CORRECT_STAGE = "bloxnet.correct"
HIGHLIGHT_RGBA = (1.0, 0.0, 0.0, 1.0)
OTHER_RGBA = (1.0, 1.0, 1.0, 1.0)
CORRECTION_VIEWS = ("front", "side")


def dropped(plan: AssemblyPlan) -> AssemblyPlan:
    """The plan with every z recomputed from the supports (Blox-Net lowers each block)."""
    blocks = [
        b.model_copy(update={"position": b.position.model_copy(update={"z": None})})
        for b in plan.blocks
    ]
    return resolve_heights(plan.model_copy(update={"blocks": blocks}))


def positions_json(plan: AssemblyPlan) -> str:
    """The plan as the Designer's positions answer had it: no z."""
    blocks = []
    for block in plan.blocks:
        item = block.to_json()
        item["position"].pop("z", None)
        blocks.append(item)
    return json.dumps(blocks, indent=1, ensure_ascii=False)


def highlighted(plan: AssemblyPlan, index: int) -> AssemblyPlan:
    """The plan with block ``index`` red and every other block white (reference §2.3)."""
    blocks = [
        b.model_copy(update={"color": HIGHLIGHT_RGBA if i == index else OTHER_RGBA})
        for i, b in enumerate(plan.blocks)
    ]
    return plan.model_copy(update={"blocks": blocks})


def _moved(instability: Instability) -> dict[str, str]:
    dx, dy, dz = instability.moved_mm
    return {
        "x": f"{dx:.2f}",
        "y": f"{dy:.2f}",
        "z": f"{dz:.2f}",
        "total": f"{instability.displacement_mm:.2f}",
        "turn_deg": f"{math.degrees(instability.rotation_change_rad):.1f}",
    }


class LLMCorrector:
    """One correction call per round, each in a fresh conversation (as the release)."""

    def __init__(
        self,
        client: LLMClient,
        *,
        temperature: float = BLOXNET_CORRECTION_TEMPERATURE,
        images: bool = True,
        image_detail: ImageDetail = "auto",
    ) -> None:
        self.client = client
        self.temperature = temperature
        self.images = images
        self.image_detail = image_detail

    def correct(
        self,
        ctx: Context,
        plan: AssemblyPlan,
        report: CheckReport,
        instability: Instability,
        *,
        sample_key: str,
    ) -> AssemblyPlan:
        prompt = render_prompt(
            "bloxnet_correct",
            target=ctx.target,
            plan_json=positions_json(plan),
            instability=instability,
            moved=_moved(instability),
            with_images=self.images,
            available_blocks=available_blocks_json(ctx.blockset),
        )
        images = []
        if self.images:
            marked = highlighted(plan, instability.index)
            images = [render_plan(marked, view=view) for view in CORRECTION_VIEWS]
        conversation = [
            system_message(render_prompt("design_system")),
            user_message(prompt, images, detail=self.image_detail),
        ]
        answer, _ = self.client.ask_json(
            conversation,
            PlanAnswer,
            stage=CORRECT_STAGE,
            temperature=self.temperature,
            sample_key=sample_key,
        )
        return dropped(answer.plan(ctx.target))


class OfflineCorrector:
    """The offline Replanner's repairs of the check's findings (no model, no images)."""

    def correct(
        self,
        ctx: Context,
        plan: AssemblyPlan,
        report: CheckReport,
        instability: Instability,
        *,
        sample_key: str,
    ) -> AssemblyPlan:
        record = IterationRecord(index=0, plan=plan, check=report, build=None)
        return OfflineReplanner().replan(ctx, [record])
