"""The answers the LLM agents expect, as pydantic models.

Tolerant where a model's habit is harmless (a bare list for a plan, a colour by name, a
suggestion as one string), strict where it matters: a plan answer is validated by the domain
parser (`plan.parse_plan`) inside a validator, so the client's re-ask loop sends the parser's
error ("block 3: field 'dimensions': a cuboid needs dimensions {x, y, z}") back to the model.
"""

from __future__ import annotations

import json
from typing import Annotated, Any, Literal

from PIL import ImageColor
from pydantic import BaseModel, ConfigDict, Field, WithJsonSchema, field_validator, model_validator

from idfra.agents.base import Feedback
from idfra.errors import PlanError
from idfra.plan import AssemblyPlan, parse_plan

# What the model is shown of one plan block under structured outputs (strict is off, so
# this documents the format; the domain parser is the judge of an answer).
BLOCK_JSON_SCHEMA: dict[str, Any] = {
    "type": "object",
    "properties": {
        "name": {"type": "string"},
        "shape": {"type": "string", "enum": ["cuboid", "cylinder"]},
        "dimensions": {
            "type": "object",
            "description": "cuboid: {x, y, z}; cylinder: {radius, height} (mm)",
            "properties": {
                "x": {"type": "number"},
                "y": {"type": "number"},
                "z": {"type": "number"},
                "radius": {"type": "number"},
                "height": {"type": "number"},
            },
        },
        "color": {"type": "array", "items": {"type": "number"}, "minItems": 4, "maxItems": 4},
        "position": {
            "type": "object",
            "description": "block centre in mm",
            "properties": {
                "x": {"type": "number"},
                "y": {"type": "number"},
                "z": {"type": "number"},
            },
            "required": ["x", "y"],
        },
        "yaw": {"type": "number", "description": "degrees about the vertical axis"},
    },
    "required": ["name", "shape", "dimensions", "position"],
}

PlanBlocks = Annotated[
    list[dict[str, Any]],
    WithJsonSchema({"type": "array", "items": BLOCK_JSON_SCHEMA}),
]

_PLAN_KEYS = ("blocks", "plan", "assembly_plan", "assembly", "structure", "design")


def _as_block_list(value: Any) -> Any:
    """The list of blocks inside a plan answer, wherever the model put it."""
    if isinstance(value, list):
        return value
    if not isinstance(value, dict):
        return value
    for key in _PLAN_KEYS:
        inner = value.get(key)
        if isinstance(inner, list):
            return inner
        if isinstance(inner, dict) and isinstance(inner.get("blocks"), list):
            return inner["blocks"]
    lists = [v for v in value.values() if isinstance(v, list) and v and isinstance(v[0], dict)]
    return lists[0] if len(lists) == 1 else value


def _normalised_block(block: Any) -> Any:
    """Small repairs of one block: a top-level x/y/z, a colour by name."""
    if not isinstance(block, dict):
        return block
    data = dict(block)
    if "position" not in data and "x" in data and "y" in data:
        data["position"] = {k: data.pop(k) for k in ("x", "y", "z") if k in data}
    color = data.get("color", data.get("colour"))
    if isinstance(color, str):
        try:
            data["color"] = [c / 255.0 for c in ImageColor.getrgb(color)[:3]] + [1.0]
        except ValueError:
            data["color"] = None  # an unknown colour name: the plan's default grey
    elif "color" not in data and "colour" in data:
        data["color"] = data["colour"]
    return data


class PlanAnswer(BaseModel):
    """A plan in the plan file format: ``{"blocks": [...]}`` or a bare list, in build order.

    ``z`` may be omitted (the initial design asks for x, y and yaw only).
    """

    model_config = ConfigDict(extra="ignore")

    # asked before the blocks, so a model checks each support before it writes the poses
    checks: Annotated[Any, WithJsonSchema({"type": "array", "items": {"type": "string"}})] = None
    blocks: PlanBlocks = Field(description="the blocks in build order (bottom-up)")

    @model_validator(mode="before")
    @classmethod
    def _find_blocks(cls, value: Any) -> Any:
        items = _as_block_list(value)
        if isinstance(items, list):
            checks = value.get("checks") if isinstance(value, dict) else None
            return {"checks": checks, "blocks": [_normalised_block(b) for b in items]}
        return value

    @model_validator(mode="after")
    def _valid_plan(self) -> PlanAnswer:
        if not self.blocks:
            raise ValueError("the plan has no blocks")
        try:
            parse_plan(self.blocks, source="plan")
        except PlanError as err:
            raise ValueError(str(err)) from None
        return self

    def plan(self, target: str | None = None) -> AssemblyPlan:
        """The validated plan (the validator already parsed it once, so this cannot fail)."""
        plan = parse_plan(self.blocks, source="plan")
        return plan.model_copy(update={"target": target}) if target else plan


def _as_text(value: Any) -> str:
    if value is None:
        return ""
    if isinstance(value, str):
        return value
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return "\n".join(value)
    return json.dumps(value, ensure_ascii=False)


def _as_items(value: Any) -> list[str]:
    if value is None:
        return []
    if isinstance(value, str):
        lines = [line.strip().lstrip("-*•").strip() for line in value.splitlines()]
        return [line for line in lines if line]
    if isinstance(value, dict):
        return [f"{k}: {_as_text(v)}" for k, v in value.items()]
    if isinstance(value, list):
        return [_as_text(v) for v in value if v not in (None, "")]
    return [_as_text(value)]


class FeedbackAnswer(Feedback):
    """The Judge's assessment (paper §III-B); extra keys a model adds are kept."""

    @model_validator(mode="before")
    @classmethod
    def _not_empty(cls, value: Any) -> Any:
        if isinstance(value, dict) and not value:
            raise ValueError(
                "the assessment is empty; give unavailable_blocks, missing_block_impact, "
                "resemblance and suggestions"
            )
        return value

    @field_validator("unavailable_blocks", "missing_block_impact", "resemblance", mode="before")
    @classmethod
    def _text(cls, value: Any) -> str:
        return _as_text(value)

    @field_validator("suggestions", mode="before")
    @classmethod
    def _items(cls, value: Any) -> list[str]:
        return _as_items(value)

    def feedback(self) -> Feedback:
        return Feedback.model_validate(self.model_dump())


_WINNER_WORDS = {
    "a": "A",
    "b": "B",
    "image a": "A",
    "image b": "B",
    "design a": "A",
    "design b": "B",
    "first": "A",
    "second": "B",
    "1": "A",
    "2": "B",
}


class WinnerAnswer(BaseModel):
    """The Selector's pairwise verdict: which of the two images, A or B."""

    model_config = ConfigDict(extra="allow")

    reason: str = ""
    winner: Literal["A", "B"]

    @field_validator("reason", mode="before")
    @classmethod
    def _reason_text(cls, value: Any) -> str:
        return _as_text(value)

    @field_validator("winner", mode="before")
    @classmethod
    def _letter(cls, value: Any) -> Any:
        if isinstance(value, int) and not isinstance(value, bool):
            value = str(value)
        if isinstance(value, str):
            word = value.strip().strip(".'\"").lower()
            return _WINNER_WORDS.get(word, value)
        return value
