"""Properties of the file parsers over generated plans, block sets and damaged files."""

from __future__ import annotations

import tempfile
from pathlib import Path

import pytest
from hypothesis import given

from idfra.blocks import load_blockset, parse_blockset
from idfra.errors import BlockSetError, InputError, PlanError
from idfra.llm.wire import Completion, MalformedCompletion, parse_completion
from idfra.plan import load_plan, parse_plan
from tests.fuzz import strategies as fz


@fz.FUZZ
@given(fz.plan_data())
def test_a_valid_plan_survives_parse_dump_parse_unchanged(data):
    plan = parse_plan(data, source="p")
    again = parse_plan(plan.to_json(), source="p")
    assert again == plan
    assert again.to_json() == plan.to_json()


@fz.FUZZ
@given(fz.broken_plan())
def test_an_invalid_plan_field_is_named_with_its_block(broken):
    with pytest.raises(PlanError) as caught:
        parse_plan(broken.data, source="p.json")
    message = str(caught.value)
    assert message.startswith(f"p.json: block {broken.index}: field '{broken.field}'"), message
    assert "\n" not in message


@fz.FUZZ
@given(fz.broken_blockset())
def test_an_invalid_block_set_field_is_named_with_its_type(broken):
    with pytest.raises(BlockSetError) as caught:
        parse_blockset(broken.data, name="s", source="s.json")
    message = str(caught.value)
    assert message.startswith("s.json: block type "), message
    assert f"field '{broken.field}'" in message, message
    assert "\n" not in message


def _one_line_error_or_value(load, data: bytes) -> None:
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "input.json"
        path.write_bytes(data)
        try:
            load(path)
        except InputError as exc:
            message = str(exc)
            assert message.startswith(str(path)), message
            assert "\n" not in message and len(message) < 400, message


@fz.FUZZ
@given(fz.plan_file())
def test_any_plan_file_gives_a_plan_or_one_line_naming_the_file(data):
    _one_line_error_or_value(load_plan, data)


@fz.FUZZ
@given(fz.blockset_file())
def test_any_block_set_file_gives_a_block_set_or_one_line_naming_the_file(data):
    _one_line_error_or_value(load_blockset, data)


@fz.FUZZ
@given(fz.completion_body())
def test_any_http_200_body_is_a_completion_or_a_retryable_fault(body):
    try:
        completion = parse_completion(body)
    except MalformedCompletion as exc:
        assert str(exc)
        return
    assert isinstance(completion, Completion)
    assert completion.input_tokens >= 0 and completion.output_tokens >= 0
