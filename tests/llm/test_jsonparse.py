"""Tolerant JSON extraction from model answers."""

from __future__ import annotations

import json

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from idfra.llm import JSONExtractError, extract_json, json_candidates

PLAN = {"name": "neck", "position": {"x": 0, "y": -12.5}, "tags": ["a}", "b//c"]}


@pytest.mark.parametrize(
    "answer",
    [
        json.dumps(PLAN),
        f"```json\n{json.dumps(PLAN, indent=2)}\n```",
        f"```\n{json.dumps(PLAN)}\n```",
        f"Here is the plan:\n{json.dumps(PLAN)}\nThat's all, it's stable.",
        '{"name": "neck", "position": {"x": 0, "y": -12.5,}, "tags": ["a}", "b//c",],}',
        '{\n  // the neck\n  "name": "neck", /* centred */\n  "position": {"x": 0, "y": -12.5},\n'
        '  "tags": ["a}", "b//c"]  # done\n}',
        "{'name': 'neck', 'position': {'x': 0, 'y': -12.5}, 'tags': ['a}', 'b//c']}",
        "<think>maybe {\"name\": \"tail\"}</think>" + json.dumps(PLAN),
    ],
    ids=["bare", "fenced", "fence-no-lang", "prose", "trailing-commas", "comments", "python",
         "think"],
)  # fmt: skip
def test_the_plan_is_read_from_every_common_wrapping(answer: str):
    assert extract_json(answer) == PLAN


def test_python_literals_true_false_none_are_read():
    assert extract_json("{'ok': True, 'why': None, 'n': -2, 'x': false}") == {
        "ok": True,
        "why": None,
        "n": -2,
        "x": False,
    }


def test_an_array_answer_is_read():
    assert extract_json("The order: [3, 1, 2].") == [3, 1, 2]


def test_a_bracket_in_prose_does_not_hide_the_object():
    candidates = json_candidates('Step [see below]: {"winner": "B"}')
    assert candidates == [{"winner": "B"}]


def test_every_object_in_the_answer_is_a_candidate_in_order():
    answer = 'First {"winner": "A"} then, corrected: {"winner": "B"}'
    assert json_candidates(answer) == [{"winner": "A"}, {"winner": "B"}]


def test_a_fenced_block_comes_before_objects_in_prose():
    answer = 'Example: {"winner": "A"}\n```json\n{"winner": "B"}\n```'
    assert json_candidates(answer)[0] == {"winner": "B"}


def test_nested_objects_of_a_parsed_answer_are_not_separate_candidates():
    assert json_candidates(json.dumps(PLAN)) == [PLAN]


def test_a_truncated_answer_is_reported_as_truncated():
    with pytest.raises(JSONExtractError, match=r"never closed .*truncated"):
        extract_json('```json\n{"name": "neck", "position": {"x": 0')


def test_an_answer_without_json_says_so():
    with pytest.raises(JSONExtractError, match="no JSON object or array"):
        extract_json("I cannot help with that.")


def test_broken_json_reports_the_decoder_position():
    with pytest.raises(JSONExtractError, match="line 1 column"):
        extract_json('{"name": "neck" "yaw": 0}')


json_values = st.recursive(
    st.none() | st.booleans() | st.integers() | st.floats(allow_nan=False) | st.text(),
    lambda children: (
        st.lists(children, max_size=4) | st.dictionaries(st.text(max_size=8), children, max_size=4)
    ),
    max_leaves=12,
)


@settings(max_examples=100, deadline=None, derandomize=True)
@given(st.dictionaries(st.text(max_size=8), json_values, max_size=5), st.sampled_from(["", "x"]))
def test_any_json_object_survives_fencing_and_prose(value: dict, prose: str):
    text = json.dumps(value, indent=1)
    answer = f"Here you go{prose}:\n```json\n{text}\n```\nDone."
    assert extract_json(answer) == value
    assert extract_json(f"Answer: {text} -- end") == value
