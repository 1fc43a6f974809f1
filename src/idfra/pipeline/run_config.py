"""What defines a run: the settings saved in the run directory's ``config.json``."""

from __future__ import annotations

from pydantic import BaseModel, field_validator

from idfra.config import DEFAULT_ITERATIONS, JUDGE_MAX_KEYFRAMES, LLM_IMAGE_DETAIL, ImageDetail
from idfra.llm.secrets import redact_url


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

    @field_validator("base_url")
    @classmethod
    def _without_password(cls, value: str | None) -> str | None:
        # the file is shared with the run; a password is given again on resume
        return None if value is None else redact_url(value)
