"""Blox-Net's rating (reference §3.1-3.2): "what is this?" guesses, then a 1-5 resemblance
rating, in one conversation at temperature 0, on the isometric render of the design.

Unlike the release, the render is taken after the design settled under gravity (what a
build would show), not of the pre-physics poses (reference §10, item 18).
"""

from __future__ import annotations

from typing import Any

import numpy as np
from pydantic import BaseModel, ConfigDict, Field, field_validator

from idfra.agents.llm.prompts import render_prompt
from idfra.config import ImageDetail
from idfra.llm import LLMClient, assistant_message, user_message

RATE_TEMPERATURE = 0.0
RATE_STAGE = "bloxnet.rate"
MAX_GUESSES = 10
MIN_RATING, MAX_RATING = 1, 5


class GuessesAnswer(BaseModel):
    """What the model thinks the structure is, most likely first."""

    model_config = ConfigDict(extra="ignore")

    description: str = ""
    guesses: list[str] = Field(min_length=1)

    @field_validator("guesses", mode="before")
    @classmethod
    def _as_list(cls, value: Any) -> Any:
        if isinstance(value, str):
            value = value.split(",")
        if isinstance(value, list):
            words = [str(v).strip() for v in value if str(v).strip()]
            return words[:MAX_GUESSES]
        return value


class RatingAnswer(BaseModel):
    """The 1-5 resemblance rating and its reason."""

    model_config = ConfigDict(extra="ignore")

    reason: str = ""
    rating: int = Field(ge=MIN_RATING, le=MAX_RATING)

    @field_validator("rating", mode="before")
    @classmethod
    def _whole_number(cls, value: Any) -> Any:
        if isinstance(value, str) and value.strip().isdigit():
            return int(value.strip())
        if isinstance(value, float) and value.is_integer():
            return int(value)
        return value


class Rating(BaseModel):
    guesses: list[str]
    description: str
    rating: int
    reason: str


class LLMRater:
    """Guesses and rating of one render, two calls in one conversation."""

    def __init__(self, client: LLMClient, *, image_detail: ImageDetail = "auto") -> None:
        self.client = client
        self.image_detail = image_detail

    def rate(self, target: str, render: np.ndarray, *, sample_key: str) -> Rating:
        conversation = [
            user_message(render_prompt("bloxnet_guess"), [render], detail=self.image_detail)
        ]
        guesses, record = self.client.ask_json(
            conversation,
            GuessesAnswer,
            stage=RATE_STAGE,
            temperature=RATE_TEMPERATURE,
            sample_key=sample_key,
        )
        conversation += [
            assistant_message(record.response_text),
            user_message(render_prompt("bloxnet_rate", target=target)),
        ]
        rating, _ = self.client.ask_json(
            conversation,
            RatingAnswer,
            stage=RATE_STAGE,
            temperature=RATE_TEMPERATURE,
            sample_key=sample_key,
        )
        return Rating(
            guesses=guesses.guesses,
            description=guesses.description,
            rating=rating.rating,
            reason=rating.reason,
        )
