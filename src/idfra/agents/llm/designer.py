"""The initial design (iteration 0): Blox-Net's four stages in one conversation.

description → plan → order → positions (paper §III-B: "a single candidate design generated
by BloxNet"). The description lists the target's features as JSON (prose is kept if a model
never answers JSON); plan and order are free text; positions is a plan with x, y and yaw.
Every z is then computed from the supports (Blox-Net drops each block from above), so a z the
model gives anyway is ignored.
"""

from __future__ import annotations

from idfra.agents.base import Context
from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.agents.llm.schemas import DescriptionAnswer, PlanAnswer
from idfra.config import TEMPERATURES
from idfra.geometry import resolve_heights
from idfra.llm import InvalidAnswerError, LLMClient, assistant_message, system_message, user_message
from idfra.llm.messages import Message
from idfra.plan import AssemblyPlan, PlacedBlock, Position

ITERATION = 0


class LLMDesigner:
    """Designer over an LLM: four calls at the paper's initial-design temperature."""

    def __init__(self, client: LLMClient, *, temperature: float = TEMPERATURES.design) -> None:
        self.client = client
        self.temperature = temperature

    def design(self, ctx: Context) -> AssemblyPlan:
        key = f"design-{ITERATION}"
        conversation: list[Message] = [
            system_message(render_prompt("design_system")),
            user_message(render_prompt("design_description", target=ctx.target)),
        ]
        conversation.append(assistant_message(self._description(conversation, key)))
        for stage, template in (("design.plan", "design_plan"), ("design.order", "design_order")):
            prompt = render_prompt(
                template, target=ctx.target, available_blocks=available_blocks_json(ctx.blockset)
            )
            conversation.append(user_message(prompt))
            text, _ = self.client.ask_text(
                conversation, stage=stage, temperature=self.temperature, sample_key=key
            )
            conversation.append(assistant_message(text))
        conversation.append(user_message(render_prompt("design_positions", target=ctx.target)))
        answer, _ = self.client.ask_json(
            conversation,
            PlanAnswer,
            stage="design.positions",
            temperature=self.temperature,
            sample_key=key,
        )
        plan = answer.plan(ctx.target)
        dropped = [b.model_copy(update={"position": _without_z(b)}) for b in plan.blocks]
        return resolve_heights(plan.model_copy(update={"blocks": dropped}))

    def _description(self, conversation: list[Message], key: str) -> str:
        """The features as JSON (re-asked if it does not parse); prose is kept as a last resort."""
        try:
            _, record = self.client.ask_json(
                conversation,
                DescriptionAnswer,
                stage="design.description",
                temperature=self.temperature,
                sample_key=key,
            )
        except InvalidAnswerError as err:
            if not err.record.response_text.strip():
                raise
            return err.record.response_text
        return record.response_text


def _without_z(block: PlacedBlock) -> Position:
    """The block's x, y only: like Blox-Net, the design's blocks are lowered onto what is below."""
    return block.position.model_copy(update={"z": None})
