"""The bookkeeping of one ask: what was asked, what came back, and how both are recorded
(a `CallRecord` for the caller, a transcript line per attempt)."""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import BaseModel

from idfra.llm.messages import Message
from idfra.llm.transcript import CallUsage, TranscriptEntry
from idfra.llm.usage import CallRecord, ResponseFormatKind, Usage


@dataclass(frozen=True)
class AskSpec:
    """What one ask_json / ask_text call asks for."""

    stage: str
    temperature: float
    sample_key: str | None
    max_tokens: int | None
    schema: type[BaseModel] | None  # None: free text


@dataclass
class Answer:
    text: str
    finish_reason: str | None
    served_model: str | None
    kind: ResponseFormatKind
    key: str | None
    cached: bool
    usage: Usage
    call_usage: CallUsage
    http_retries: int
    temperature_sent: bool


def call_record(
    model: str,
    spec: AskSpec,
    attempts: int,
    answer: Answer,
    error: str | None,
    cached: bool,
    spent: Usage,
) -> CallRecord:
    """What an ask cost and gave, for the caller."""
    return CallRecord(
        stage=spec.stage,
        model=model,
        temperature=spec.temperature,
        sample_key=spec.sample_key,
        attempts=attempts,
        response_format=answer.kind,
        response_text=answer.text,
        ok=error is None,
        error=error,
        cached=cached,
        usage=spent,
    )


def answer_entry(
    model: str,
    spec: AskSpec,
    attempt: int,
    answer: Answer,
    error: str | None,
    messages: list[Message],
) -> TranscriptEntry:
    """The transcript line of one attempt that got an answer."""
    return TranscriptEntry(
        stage=spec.stage,
        model=model,
        served_model=answer.served_model,
        temperature=spec.temperature,
        temperature_sent=answer.temperature_sent,
        sample_key=spec.sample_key,
        attempt=attempt,
        response_format=answer.kind,
        messages=messages,
        response=answer.text,
        finish_reason=answer.finish_reason,
        ok=error is None,
        error=error,
        usage=answer.call_usage,
        images_sent=answer.usage.images_sent,
        latency_s=answer.usage.latency_s,
        http_retries=answer.http_retries,
        cached=answer.cached,
        cache_key=answer.key,
    )


def failure_entry(
    model: str,
    spec: AskSpec,
    attempt: int,
    *,
    response_format: ResponseFormatKind,
    temperature_sent: bool,
    messages: list[Message],
    error: str,
) -> TranscriptEntry:
    """The transcript line of an attempt the server failed."""
    return TranscriptEntry(
        stage=spec.stage,
        model=model,
        temperature=spec.temperature,
        temperature_sent=temperature_sent,
        sample_key=spec.sample_key,
        attempt=attempt,
        response_format=response_format,
        messages=messages,
        ok=False,
        error=error,
    )
