"""The record of an ask for its caller, and its transcript lines."""

from __future__ import annotations

from idfra.llm.calls import Answer, AskSpec, answer_entry, call_record, failure_entry
from idfra.llm.transcript import CallUsage
from idfra.llm.usage import Usage

SPEC = AskSpec("judge", 0.4, "3", None, None)
ANSWER = Answer(
    text="{}",
    finish_reason="stop",
    served_model="m-2",
    kind="json_object",
    key="k",
    cached=False,
    usage=Usage(calls=1, images_sent=2, latency_s=0.5),
    call_usage=CallUsage(input_tokens=10, output_tokens=2),
    http_retries=1,
    temperature_sent=True,
)


def test_a_call_record_says_what_was_asked_and_whether_it_worked():
    ok = call_record("m", SPEC, 1, ANSWER, None, False, Usage(calls=1))
    assert (ok.stage, ok.sample_key, ok.ok, ok.response_format) == (
        "judge",
        "3",
        True,
        "json_object",
    )
    failed = call_record("m", SPEC, 3, ANSWER, "bad", True, Usage())
    assert (failed.ok, failed.error, failed.attempts, failed.cached) == (False, "bad", 3, True)


def test_transcript_lines_of_an_answer_and_of_a_failure():
    line = answer_entry("m", SPEC, 2, ANSWER, None, [])
    assert (line.attempt, line.served_model, line.images_sent, line.http_retries) == (
        2,
        "m-2",
        2,
        1,
    )
    assert line.ok and line.usage.input_tokens == 10 and line.cache_key == "k"
    failure = failure_entry(
        "m", SPEC, 1, response_format="text", temperature_sent=False, messages=[], error="HTTP 500"
    )
    assert (failure.ok, failure.error, failure.response, failure.temperature_sent) == (
        False,
        "HTTP 500",
        None,
        False,
    )
