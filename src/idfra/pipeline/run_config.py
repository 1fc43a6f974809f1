"""What defines a run: the settings saved in the run directory's ``config.json``."""

from __future__ import annotations

from pydantic import BaseModel

from idfra.config import DEFAULT_ITERATIONS, JUDGE_MAX_KEYFRAMES, LLM_IMAGE_DETAIL, ImageDetail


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
