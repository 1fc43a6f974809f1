"""What a model's answer must be: JSON that validates as the asked schema, or a reason to
send back to the model with the next attempt (the instructor-style re-ask)."""

from __future__ import annotations

from typing import TypeVar

from pydantic import BaseModel, ValidationError

from idfra.errors import LLMAnswerError
from idfra.llm.jsonparse import JSONExtractError, json_candidates
from idfra.llm.usage import CallRecord

ModelT = TypeVar("ModelT", bound=BaseModel)

MAX_SCHEMA_PROBLEMS = 8
REASK_JSON = (
    "Your previous answer could not be used: {error}\n"
    "Answer again with only the corrected JSON, nothing else."
)
REASK_TEXT = "Your previous answer was empty. Please answer the request above."


class InvalidAnswerError(LLMAnswerError):
    """No valid answer after the allowed re-asks; `record` holds what the attempts cost."""

    def __init__(self, message: str, record: CallRecord) -> None:
        super().__init__(message)
        self.record = record


class AnswerRejected(ValueError):
    """An answer failed to parse or validate; the message is what goes back to the model."""


def parse_answer(text: str, schema: type[ModelT]) -> ModelT:
    """The first JSON value in `text` that validates as `schema`.

    Raises:
        AnswerRejected: with a message fit to send back to the model.
    """
    try:
        values = json_candidates(text)
    except JSONExtractError as err:
        raise AnswerRejected(str(err)) from err
    first_error: ValidationError | None = None
    for value in values:
        try:
            return schema.model_validate(value)
        except ValidationError as err:
            first_error = first_error or err
    assert first_error is not None
    raise AnswerRejected(describe_validation_error(first_error))


def describe_validation_error(err: ValidationError) -> str:
    """A pydantic error as one line naming each wrong field."""
    problems = err.errors()
    parts = [
        f"{'.'.join(str(p) for p in problem['loc']) or '(top level)'}: {problem['msg']}"
        for problem in problems[:MAX_SCHEMA_PROBLEMS]
    ]
    if len(problems) > MAX_SCHEMA_PROBLEMS:
        parts.append(f"and {len(problems) - MAX_SCHEMA_PROBLEMS} more")
    return f"the JSON does not match the expected {err.title} schema: " + "; ".join(parts)
