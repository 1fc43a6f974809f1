"""Reading a request body into its model: each way a body can be wrong, word for word."""

from __future__ import annotations

import json

import pytest
from pydantic import BaseModel, ConfigDict

from idfra.survey.body import BadBody, PairId, Token, is_json, parse_body


class Vote(BaseModel):
    model_config = ConfigDict(extra="forbid", strict=True)

    participant: Token
    pair: PairId


JSON = "application/json"


def body(**fields: str) -> bytes:
    return json.dumps(fields).encode()


@pytest.mark.parametrize(
    ("content_type", "expected"),
    [(JSON, True), ("Application/JSON; charset=utf-8", True), (" application/json ;x", True),
     ("application/json-seq", False), ("text/plain", False), ("", False), (None, False)],
)  # fmt: skip
def test_only_a_json_media_type_is_json(content_type: str | None, expected: bool):
    assert is_json(content_type) is expected


def test_a_good_body_is_its_model():
    vote = parse_body(Vote, b'{"participant": "ab-_9Z", "pair": "giraffe 0"}', JSON)
    assert (vote.participant, vote.pair) == ("ab-_9Z", "giraffe 0")
    longest = parse_body(Vote, body(participant="t" * 200, pair="p" * 200), JSON)
    assert len(longest.participant) == len(longest.pair) == 200


@pytest.mark.parametrize(
    ("raw", "content_type", "message"),
    [
        (b"{}", "text/plain", "the body must be application/json"),
        (b"\xff", JSON, "the body is not UTF-8 text"),
        (b"[" * 100_000, JSON, "the body's JSON is nested too deeply"),
        (b"{nope", JSON, "the body is not JSON"),
        (b"[]", JSON, "body: Input should be a valid dictionary or instance of Vote"),
        (b'{"participant": "a"}', JSON, "pair: Field required"),
        (b'{"participant": "a b", "pair": "p"}', JSON,
         "participant: Value error, must be a token of letters, digits, '-' and '_'"),
        (b'{"participant": "", "pair": "p"}', JSON,
         "participant: Value error, must be a token of letters, digits, '-' and '_'"),
        (body(participant="t" * 201, pair="p"), JSON,
         "participant: Value error, must be a token of letters, digits, '-' and '_'"),
        (b'{"participant": "a", "pair": ""}', JSON,
         "pair: Value error, must be printable text of 1 to 200 characters"),
        (b'{"participant": "a", "pair": "a\\nb"}', JSON,
         "pair: Value error, must be printable text of 1 to 200 characters"),
        (body(participant="a", pair="p" * 201), JSON,
         "pair: Value error, must be printable text of 1 to 200 characters"),
    ],
)  # fmt: skip
def test_a_bad_body_says_what_is_wrong(raw: bytes, content_type: str, message: str):
    with pytest.raises(BadBody) as caught:
        parse_body(Vote, raw, content_type)
    assert str(caught.value) == message


def test_a_body_nested_too_deeply_inside_the_object_is_bad_too():
    raw = b'{"participant": "a", "pair": ' + b"[" * 50_000 + b"]" * 50_000 + b"}"
    with pytest.raises(BadBody):
        parse_body(Vote, raw, JSON)


def test_the_shortest_pair_id_and_a_token_of_every_allowed_character_are_taken():
    every = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789-_"
    vote = parse_body(Vote, body(participant=every, pair="p"), JSON)
    assert (vote.participant, vote.pair) == (every, "p")
