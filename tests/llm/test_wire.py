"""Completion bodies as the client reads them, and the response formats it sends."""

from __future__ import annotations

import json

import pytest
from pydantic import BaseModel

from idfra.llm.wire import MalformedCompletion, format_request, parse_completion


class Verdict(BaseModel):
    score: int


def test_a_completion_body_gives_text_usage_and_model():
    body = {
        "choices": [{"message": {"content": "hi"}, "finish_reason": "stop"}],
        "usage": {"prompt_tokens": 12, "completion_tokens": -3},
        "model": "m",
    }
    completion = parse_completion(json.dumps(body).encode())
    assert completion.choices[0].message.content == "hi"
    assert (completion.input_tokens, completion.output_tokens, completion.model) == (12, 0, "m")


@pytest.mark.parametrize(
    ("body", "says"),
    [(b"<html>", "not JSON"), (b"[]", "a JSON list"), (b'{"choices": 1}', "choices")],
)
def test_a_body_that_is_not_a_completion_is_malformed(body, says):
    with pytest.raises(MalformedCompletion, match=says):
        parse_completion(body)


def test_response_formats_by_kind():
    schema = format_request("json_schema", Verdict)
    assert schema["json_schema"]["name"] == "Verdict" and schema["json_schema"]["strict"] is False
    assert format_request("json_object", Verdict) == {"type": "json_object"}
    assert format_request("none", Verdict) is None and format_request("text", None) is None
