"""The server's side of a call: a chat completion as this client reads it, and what a failed
request leaves behind. A body that is not a completion (an HTML page from a proxy, ``[]``,
plain text) is a server fault to retry, never an AttributeError deep in the client."""

from __future__ import annotations

import json
import re
from typing import Any

import openai
from pydantic import BaseModel, ValidationError

from idfra.llm.answers import describe_validation_error
from idfra.llm.usage import ResponseFormatKind

MAX_ERROR_DETAIL_CHARS = 300
_SCHEMA_NAME = re.compile(r"[^A-Za-z0-9_-]")


class ServerFault(Exception):
    """What a failed request left behind (its error, secrets redacted): an LLMError's cause."""


class MalformedCompletion(Exception):
    """An HTTP 200 whose body is not a chat completion (an HTML page, `[]`, not JSON)."""


class _WireMessage(BaseModel):
    content: str | None = None
    refusal: str | None = None


class _WireChoice(BaseModel):
    message: _WireMessage | None = None
    finish_reason: str | None = None


class _WireUsage(BaseModel):
    prompt_tokens: int | None = None
    completion_tokens: int | None = None


class Completion(BaseModel):
    """The parts of a chat.completion object this client reads, validated."""

    choices: list[_WireChoice]
    usage: _WireUsage | None = None
    model: str | None = None

    @property
    def input_tokens(self) -> int:
        return max(0, (self.usage.prompt_tokens or 0) if self.usage else 0)

    @property
    def output_tokens(self) -> int:
        return max(0, (self.usage.completion_tokens or 0) if self.usage else 0)


def parse_completion(body: bytes) -> Completion:
    """A server's HTTP 200 body as a chat completion.

    Raises:
        MalformedCompletion: the body is not JSON, or not a chat.completion object.
    """
    try:
        value = json.loads(body)
    except (ValueError, RecursionError):
        start = body[:40].decode("utf-8", "replace")
        raise MalformedCompletion(f"not JSON: {' '.join(start.split())!r}") from None
    if not isinstance(value, dict):
        raise MalformedCompletion(f"a JSON {type(value).__name__}, not an object")
    try:
        return Completion.model_validate(value)
    except ValidationError as err:
        raise MalformedCompletion(describe_validation_error(err)) from None


def error_detail(err: openai.APIStatusError) -> str:
    body = err.body
    if isinstance(body, dict):
        message = body.get("message") or body.get("error") or body
        detail = message if isinstance(message, str) else str(message)
    elif isinstance(body, str) and body:
        detail = body
    else:
        detail = err.message
    detail = " ".join(detail.split())
    if len(detail) > MAX_ERROR_DETAIL_CHARS:
        detail = detail[: MAX_ERROR_DETAIL_CHARS - 1] + "…"
    return detail


def format_request(
    kind: ResponseFormatKind, schema: type[BaseModel] | None
) -> dict[str, Any] | None:
    """The ``response_format`` a request carries for `kind` (None: none at all)."""
    if kind == "json_schema" and schema is not None:
        return {
            "type": "json_schema",
            "json_schema": {
                "name": _SCHEMA_NAME.sub("_", schema.__name__)[:64] or "answer",
                "schema": schema.model_json_schema(),
                "strict": False,
            },
        }
    if kind == "json_object":
        return {"type": "json_object"}
    return None
