"""An answer is JSON that validates as the schema, or a reason fit to send back to the model."""

from __future__ import annotations

import pytest
from pydantic import BaseModel

from idfra.llm.answers import MAX_SCHEMA_PROBLEMS, AnswerRejected, parse_answer


class Verdict(BaseModel):
    score: int
    note: str = ""


def test_the_first_json_value_that_validates_wins():
    text = 'Here: {"score": "high"} or rather ```json\n{"score": 7}\n```'
    assert parse_answer(text, Verdict) == Verdict(score=7)


def test_a_wrong_field_is_named_in_the_reason():
    with pytest.raises(AnswerRejected, match=r"score: Input should be a valid integer"):
        parse_answer('{"score": "high"}', Verdict)
    with pytest.raises(AnswerRejected):
        parse_answer("no json at all", Verdict)


def test_many_problems_are_cut_to_a_few_and_counted():
    class Many(BaseModel):
        values: list[int]

    bad = "[" + ", ".join(['"x"'] * (MAX_SCHEMA_PROBLEMS + 3)) + "]"
    with pytest.raises(AnswerRejected, match=r"and 3 more$"):
        parse_answer(f'{{"values": {bad}}}', Many)
