"""Reading a request's JSON body into a model, whatever a client sends: anything that is not
a small JSON object of the expected fields is ``BadBody`` (the app answers 422), never an
exception from the decoder or the database."""

from __future__ import annotations

import json
from typing import Annotated, TypeVar

from pydantic import AfterValidator, BaseModel, ValidationError

from idfra.config import SURVEY_MAX_ID_CHARS

JSON_MEDIA_TYPE = "application/json"
TOKEN_CHARS = frozenset("ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_")

Model = TypeVar("Model", bound=BaseModel)


class BadBody(ValueError):
    """The body is not what the route takes; the message says what was wrong."""


def _token(value: str) -> str:
    if not 0 < len(value) <= SURVEY_MAX_ID_CHARS or not set(value) <= TOKEN_CHARS:
        raise ValueError("must be a token of letters, digits, '-' and '_'")
    return value


def _pair_id(value: str) -> str:
    if not 0 < len(value) <= SURVEY_MAX_ID_CHARS or not value.isprintable():
        raise ValueError(f"must be printable text of 1 to {SURVEY_MAX_ID_CHARS} characters")
    return value


Token = Annotated[str, AfterValidator(_token)]  # a participant id or an invitation code
PairId = Annotated[str, AfterValidator(_pair_id)]


def is_json(content_type: str | None) -> bool:
    return (content_type or "").split(";")[0].strip().lower() == JSON_MEDIA_TYPE


def parse_body(model: type[Model], raw: bytes, content_type: str | None) -> Model:
    """``raw`` as ``model``; ``BadBody`` saying the first thing that is wrong."""
    if not is_json(content_type):
        raise BadBody(f"the body must be {JSON_MEDIA_TYPE}")
    try:
        value = json.loads(raw.decode("utf-8"))
    except UnicodeDecodeError:
        raise BadBody("the body is not UTF-8 text") from None
    except RecursionError:
        raise BadBody("the body's JSON is nested too deeply") from None
    except ValueError:
        raise BadBody("the body is not JSON") from None
    try:
        return model.model_validate(value)
    except RecursionError:
        raise BadBody("the body's JSON is nested too deeply") from None
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"]) or "body"
        raise BadBody(f"{where}: {first['msg']}") from None
