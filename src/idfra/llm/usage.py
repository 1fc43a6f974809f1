"""What model calls cost: tokens, dollars, images and time, per call and accumulated."""

from __future__ import annotations

from typing import Literal

from pydantic import BaseModel

ResponseFormatKind = Literal["json_schema", "json_object", "none", "text"]


class Usage(BaseModel):
    """Accumulated usage. Cache hits cost nothing and are counted apart from network calls."""

    calls: int = 0  # requests the server answered
    cache_hits: int = 0  # answers replayed from the run's cache
    input_tokens: int = 0
    output_tokens: int = 0
    cost_usd: float = 0.0
    unpriced_calls: int = 0  # calls to a model the price table does not know (cost 0)
    images_sent: int = 0
    latency_s: float = 0.0  # wall time spent waiting for the model, retries included

    def add(self, other: Usage) -> None:
        """Add `other` into this accumulator, in place."""
        for name in type(self).model_fields:
            setattr(self, name, getattr(self, name) + getattr(other, name))

    def __add__(self, other: Usage) -> Usage:
        total = self.model_copy()
        total.add(other)
        return total

    def __sub__(self, other: Usage) -> Usage:
        """The usage between two snapshots (`later - earlier`)."""
        fields = type(self).model_fields
        return Usage(**{name: getattr(self, name) - getattr(other, name) for name in fields})


class CallRecord(BaseModel):
    """One `ask_json` / `ask_text`: the answer it settled on and what all its attempts cost."""

    stage: str
    model: str
    temperature: float
    sample_key: str | None
    attempts: int  # answers requested: 1, or more after re-asks
    response_format: ResponseFormatKind  # what the last attempt asked the server for
    response_text: str  # the last answer's text
    ok: bool
    error: str | None = None  # why the last answer was rejected, when not ok
    cached: bool  # every attempt replayed from the cache
    usage: Usage
