"""LLMClient against a real HTTP server on 127.0.0.1 speaking Chat Completions."""

from __future__ import annotations

import socket
from collections.abc import Callable
from typing import Any

import pytest

from idfra.errors import ConfigError, LLMAnswerError, LLMError
from idfra.llm import LLMClient, system_message, user_message
from tests.fake_openai_server import FakeOpenAIServer, Status, Text, by_temperature, last_user_text
from tests.llm.conftest import API_KEY, VALID, Verdict

MakeClient = Callable[..., LLMClient]
PROMPT = [system_message("You judge block builds."), user_message("Judge the giraffe.")]


def test_plain_json_answer_validates_as_the_schema(fake_openai: FakeOpenAIServer, make_client):
    fake_openai.push(VALID)
    verdict, record = make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    assert verdict == Verdict(resemblance="a tall neck", score=7, suggestions=["longer legs"])
    assert (record.ok, record.attempts, record.cached) == (True, 1, False)
    sent = fake_openai.requests[0]
    assert (sent["model"], sent["temperature"]) == ("gpt-4o", 0.4)
    assert sent["response_format"]["type"] == "json_schema"
    assert sent["response_format"]["json_schema"]["name"] == "Verdict"
    assert sent["response_format"]["json_schema"]["strict"] is False
    assert "score" in sent["response_format"]["json_schema"]["schema"]["properties"]
    assert fake_openai.received[0].headers["authorization"] == f"Bearer {API_KEY}"


def test_fenced_json_in_prose_with_comments_and_trailing_commas_is_read(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push(
        "Sure! Here is my verdict:\n```json\n{\n  // what it looks like\n"
        '  "resemblance": "a tall neck",\n  "score": 7,\n  "suggestions": ["legs",],\n}\n```\n'
        "Let me know if you need more."
    )
    verdict, _ = make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert verdict.score == 7
    assert verdict.suggestions == ["legs"]


def test_truncated_answer_is_asked_again_with_the_error_at_the_same_temperature(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    truncated = '{"resemblance": "a tall neck", "sco'
    fake_openai.push(truncated, VALID)
    verdict, record = make_client().ask_json(PROMPT, Verdict, stage="position", temperature=0.25)

    assert verdict.score == 7
    assert record.attempts == 2
    assert record.usage.calls == 2
    first, second = fake_openai.requests
    assert second["temperature"] == first["temperature"] == 0.25
    assert second["messages"][: len(PROMPT)] == first["messages"]
    assert second["messages"][-2] == {"role": "assistant", "content": truncated}
    assert "truncated" in last_user_text(second)


def test_schema_violation_is_asked_again_naming_the_missing_field(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push('{"resemblance": "a tall neck"}', VALID)
    make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    reask = last_user_text(fake_openai.requests[1])
    assert "score" in reask
    assert "Field required" in reask


def test_three_invalid_answers_raise_an_answer_error_with_what_they_cost(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push("no idea", '{"score": "many"}', "[1, 2")
    with pytest.raises(LLMAnswerError) as caught:
        make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    assert len(fake_openai.requests) == 3
    assert {r["temperature"] for r in fake_openai.requests} == {0.4}
    record = caught.value.record
    assert (record.ok, record.attempts, record.usage.calls) == (False, 3, 3)
    assert "never closed" in str(caught.value)


def test_rate_limit_waits_as_retry_after_says_then_succeeds(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, sleeps: list[float]
):
    fake_openai.push(Status(429, "slow down", headers={"Retry-After": "0.01"}), VALID)
    client = make_client(backoff_base_s=10.0, backoff_max_s=10.0)  # a backoff would be seen
    verdict, record = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    assert verdict.score == 7
    assert sleeps == [0.01]
    assert record.usage.calls == 1  # the refused request is not an answered call


def test_retry_after_is_capped(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, sleeps: list[float]
):
    fake_openai.push(Status(503, headers={"Retry-After": "3600"}), VALID)
    make_client(retry_after_max_s=0.02).ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert sleeps == [0.02]


def test_server_errors_are_retried_with_growing_backoff(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, sleeps: list[float]
):
    fake_openai.push(Status(500), Status(502), VALID)
    client = make_client(backoff_base_s=0.004, backoff_max_s=1.0)
    verdict, _ = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    assert verdict.score == 7
    assert len(sleeps) == 2
    assert 0.002 <= sleeps[0] <= 0.004  # base × jitter in [0.5, 1]
    assert 0.004 <= sleeps[1] <= 0.008


def test_retries_are_bounded(fake_openai: FakeOpenAIServer, make_client: MakeClient):
    fake_openai.default = Status(500, "overloaded")
    with pytest.raises(LLMError, match=r"HTTP 500 .* gave up after 3 tries"):
        make_client(max_retries=2).ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert len(fake_openai.requests) == 3


@pytest.mark.parametrize("status", [400, 401, 404])
def test_client_errors_fail_at_once_naming_status_and_endpoint_but_not_the_key(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, sleeps: list[float], status: int
):
    fake_openai.push(Status(status, f"Incorrect API key provided: {API_KEY}."))
    with pytest.raises(LLMError) as caught:
        make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)

    message = str(caught.value)
    assert f"HTTP {status}" in message
    assert f"{fake_openai.url}/chat/completions" in message
    assert API_KEY not in message
    assert "\n" not in message
    assert not isinstance(caught.value, LLMAnswerError)
    assert len(fake_openai.requests) == 1
    assert sleeps == []


def test_a_timeout_is_retried(fake_openai: FakeOpenAIServer, make_client: MakeClient):
    fake_openai.push(Text(VALID, delay_s=1.0), VALID)
    verdict, _ = make_client(timeout_s=0.3).ask_json(
        PROMPT, Verdict, stage="judge", temperature=0.4
    )
    assert verdict.score == 7
    assert len(fake_openai.requests) == 2


def test_an_unreachable_server_fails_after_bounded_retries(make_client: MakeClient):
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        port = probe.getsockname()[1]
    client = make_client(base_url=f"http://127.0.0.1:{port}/v1", max_retries=1)
    with pytest.raises(LLMError, match=r"connection failed .* gave up after 2 tries"):
        client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)


def _refuse(kinds: set[str]) -> Callable[[dict[str, Any]], Status | str]:
    def reply(request: dict[str, Any]) -> Status | str:
        kind = request.get("response_format", {}).get("type")
        if kind in kinds:
            return Status(400, f"Invalid parameter: response_format of type {kind} is unsupported")
        return f"```json\n{VALID}\n```"

    return reply


def test_a_server_refusing_response_format_gets_plain_requests_from_then_on(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.default = _refuse({"json_schema", "json_object"})
    client = make_client()
    verdict, record = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4, sample_key=2)

    assert verdict.score == 7
    assert record.response_format == "none"
    kinds = [r.get("response_format", {}).get("type") for r in fake_openai.requests]
    assert kinds == ["json_schema", "json_object", None, None]
    assert client.response_format == "none"


def test_a_server_refusing_only_json_schema_gets_json_object(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.default = _refuse({"json_schema"})
    _, record = make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert record.response_format == "json_object"
    assert [r["response_format"]["type"] for r in fake_openai.requests] == [
        "json_schema",
        "json_object",
    ]


def test_a_model_refusing_temperature_is_asked_without_one(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    def reply(request: dict[str, Any]) -> Status | str:
        if "temperature" in request:
            return Status(400, "Unsupported value: 'temperature' does not support 0.4.")
        return VALID

    fake_openai.default = reply
    verdict, _ = make_client(model="o4-mini").ask_json(
        PROMPT, Verdict, stage="judge", temperature=0.4
    )
    assert verdict.score == 7
    assert "temperature" not in fake_openai.requests[-1]


def test_usage_and_cost_accumulate_at_gpt4o_prices(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push(*[Text(VALID, prompt_tokens=1000, completion_tokens=200)] * 2)
    client = make_client()
    client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4, sample_key=0)
    before = client.usage
    _, record = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4, sample_key=1)

    usage = client.usage
    assert (usage.calls, usage.input_tokens, usage.output_tokens) == (2, 2000, 400)
    # 2000 × $2.50/M + 400 × $10.00/M
    assert usage.cost_usd == pytest.approx(0.009)
    assert record.usage.cost_usd == pytest.approx(0.0045)
    assert (usage - before).cost_usd == pytest.approx(0.0045)
    assert usage.latency_s > 0
    assert usage.unpriced_calls == 0


def test_an_unknown_model_costs_nothing_and_is_flagged(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push(Text(VALID, prompt_tokens=1000, completion_tokens=200))
    client = make_client(model="llama3.1:8b")
    client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert (client.usage.cost_usd, client.usage.unpriced_calls) == (0.0, 1)
    assert client.usage.input_tokens == 1000


def test_price_overrides_apply(fake_openai: FakeOpenAIServer, make_client: MakeClient):
    fake_openai.push(Text(VALID, prompt_tokens=1_000_000, completion_tokens=0))
    client = make_client(model="my-vllm-model", prices={"my-vllm-model": (1.0, 2.0)})
    client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert client.usage.cost_usd == pytest.approx(1.0)


def test_ask_text_returns_the_answer_and_reasks_an_empty_one(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push("", "A giraffe: four legs, a long neck.")
    text, record = make_client().ask_text(PROMPT, stage="description", temperature=0.5)
    assert text.startswith("A giraffe")
    assert record.attempts == 2
    assert "response_format" not in fake_openai.requests[0]


def test_no_key_and_no_base_url_is_a_configuration_error():
    with pytest.raises(ConfigError, match="OPENAI_API_KEY"):
        LLMClient(env={})


def test_a_base_url_alone_gets_a_dummy_key(fake_openai: FakeOpenAIServer):
    fake_openai.push(VALID)
    with LLMClient(env={"OPENAI_BASE_URL": fake_openai.url}, backoff_base_s=0.001) as client:
        client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert fake_openai.received[0].headers["authorization"] == "Bearer not-needed"


def test_a_malformed_base_url_is_a_configuration_error():
    with pytest.raises(ConfigError, match="base URL"):
        LLMClient(base_url="localhost:8000", env={})


def test_the_fake_server_can_route_replies_by_temperature(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.default = by_temperature({0.4: ["not json", VALID], 0.0: '{"winner": "B"}'})
    client = make_client()
    verdict, record = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    winner, _ = client.ask_text(PROMPT, stage="selector", temperature=0.0)

    assert (verdict.score, record.attempts) == (7, 2)
    assert winner == '{"winner": "B"}'
