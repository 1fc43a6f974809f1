"""The initial design (iteration 0): Blox-Net's four stages in one conversation.

description → plan → order → positions (paper §III-B: "a single candidate design generated
by BloxNet"). Description, plan and order are free text (any answer is kept, so a server's
replies are never re-asked out of turn); positions is a plan with x, y and yaw.
Every z is then computed from the supports (Blox-Net drops each block from above), so a z the
model gives anyway is ignored.
"""

from __future__ import annotations

from idfra.agents.base import Context
from idfra.agents.llm.prompts import available_blocks_json, render_prompt
from idfra.agents.llm.schemas import PlanAnswer
from idfra.config import TEMPERATURES
from idfra.geometry import resolve_heights
from idfra.lessons import LessonStore, lessons_text
from idfra.llm import LLMClient, assistant_message, system_message, user_message
from idfra.llm.messages import Message
from idfra.plan import AssemblyPlan, PlacedBlock, Position
from idfra.reach import order_for_reach

ITERATION = 0


class LLMDesigner:
    """Designer over an LLM: four calls at the paper's initial-design temperature."""

    def __init__(
        self,
        client: LLMClient,
        *,
        temperature: float = TEMPERATURES.design,
        lessons: LessonStore | None = None,
    ) -> None:
        """Args:
        lessons: the lessons database; its most relevant lessons go into the plan prompt.
        """
        self.client = client
        self.temperature = temperature
        self.lessons = lessons

    def design(self, ctx: Context) -> AssemblyPlan:
        key = f"design-{ITERATION}"
        conversation: list[Message] = [system_message(render_prompt("design_system"))]
        available = available_blocks_json(ctx.blockset)
        lessons = lessons_text(self.lessons.lessons(), ctx.blockset) if self.lessons else ""
        for stage in ("description", "plan", "order"):
            prompt = render_prompt(
                f"design_{stage}", target=ctx.target, available_blocks=available, lessons=lessons
            )
            conversation.append(user_message(prompt))
            text, _ = self.client.ask_text(
                conversation, stage=f"design.{stage}", temperature=self.temperature, sample_key=key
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
        resolved = resolve_heights(plan.model_copy(update={"blocks": dropped}))
        # the Order stage's order, unless a block would come down into one placed before it
        return order_for_reach(resolved)[0]


def _without_z(block: PlacedBlock) -> Position:
    """The block's x, y only: like Blox-Net, the design's blocks are lowered onto what is below."""
    return block.position.model_copy(update={"z": None})
