"""What defines a run: the settings saved in the run directory's ``config.json``."""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

from pydantic import BaseModel, field_validator

from idfra.config import (
    DEFAULT_ITERATIONS,
    DEFAULT_PLACEMENT_ERROR_MM,
    JUDGE_MAX_KEYFRAMES,
    LLM_IMAGE_DETAIL,
    ImageDetail,
)
from idfra.llm.secrets import redact_url

if TYPE_CHECKING:
    from idfra.agents.base import IterationRecord

# --patience by agent: the paper runs a fixed 10 iterations with the LLM agents
PATIENCE_DEFAULTS = {"llm": 0, "offline": 3}


class RunConfig(BaseModel):
    """Everything that defines a run (saved in config.json; never a secret)."""

    target: str
    blockset: str  # the name or path the user gave
    iterations: int = DEFAULT_ITERATIONS
    agent: str = "offline"
    model: str | None = None
    base_url: str | None = None
    seed: int = 0
    gif: bool = True
    build_facts: bool = True
    snap: bool = True
    image_detail: ImageDetail = LLM_IMAGE_DETAIL
    max_keyframes: int = JUDGE_MAX_KEYFRAMES
    initial_plan: str | None = None
    patience: int | None = None  # None: the agent's default (PATIENCE_DEFAULTS); 0: off
    lessons: str | None = None  # the lessons database; None: no lessons
    placement_error_mm: float = DEFAULT_PLACEMENT_ERROR_MM  # the robot's (Selector, Replanner)

    @property
    def effective_patience(self) -> int:
        """How many unchanged iterations in a row end the run (0: never)."""
        if self.patience is not None:
            return self.patience
        return PATIENCE_DEFAULTS.get(self.agent, 0)

    @field_validator("base_url")
    @classmethod
    def _without_password(cls, value: str | None) -> str | None:
        # the file is shared with the run; a password is given again on resume
        return None if value is None else redact_url(value)


def unchanged_streak(records: Sequence[IterationRecord]) -> int:
    """How many of the latest iterations built the same plan as the one before them."""
    streak = 0
    for later, earlier in zip(reversed(records), list(reversed(records))[1:], strict=False):
        if later.plan.to_json()["blocks"] != earlier.plan.to_json()["blocks"]:
            break
        streak += 1
    return streak
