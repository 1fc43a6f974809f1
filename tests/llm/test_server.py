"""A misbehaving model server: answers that are not completions, drips, and secrets it echoes."""

from __future__ import annotations

import json
import stat
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from idfra.errors import ConfigError, LLMError
from idfra.llm import LLMClient, read_transcript, user_message
from idfra.llm.wire import ServerFault
from tests.fake_openai_server import FakeOpenAIServer, Raw, Status, Text, completion
from tests.llm.conftest import API_KEY, VALID, Verdict

MakeClient = Callable[..., LLMClient]
PROMPT = [user_message("Judge the giraffe.")]
PASSWORD = "hunter2-s3cret-pw"
NOT_COMPLETIONS = {
    "html": Raw(b"<html><body>Bad gateway</body></html>", content_type="text/html"),
    "empty list": Raw(b"[]"),
    "not json": Raw(b"upstream timed out"),
    "choices not a list": Raw(b'{"choices": 3}'),
    "message not an object": Raw(b'{"choices": [{"message": 5}]}'),
}


@pytest.mark.parametrize("case", list(NOT_COMPLETIONS))
def test_an_http_200_that_is_not_a_completion_is_retried(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, case: str
):
    fake_openai.push(NOT_COMPLETIONS[case], VALID)
    verdict, record = make_client().ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert verdict.score == 7
    assert len(fake_openai.requests) == 2
    assert record.attempts == 1  # a server fault is not a re-ask


@pytest.mark.parametrize("case", list(NOT_COMPLETIONS))
def test_a_server_that_never_answers_a_completion_ends_in_a_clean_llm_error(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, case: str, run_dir: Path
):
    fake_openai.default = NOT_COMPLETIONS[case]
    with pytest.raises(LLMError) as caught:
        make_client(max_retries=2).ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    message = str(caught.value)
    assert message.startswith("judge: an answer that is not a chat completion")
    assert message.endswith("gave up after 3 tries")
    assert isinstance(caught.value.__cause__, ServerFault)
    assert len(fake_openai.requests) == 3
    assert read_transcript(run_dir)[-1]["ok"] is False


def _dripped_completion(drip_s: float) -> Raw:
    body = json.dumps(completion({"model": "gpt-4o"}, Text(VALID))).encode()
    return Raw(body, drip_s=drip_s, drip_bytes=8)


def test_a_server_dripping_bytes_is_cut_at_the_request_deadline(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    # each byte arrives well within the 1 s silence limit; the whole answer would take ~5 s
    fake_openai.push(_dripped_completion(0.25))
    client = make_client(timeout_s=1.0, request_timeout_s=0.8, max_retries=0)
    started = time.monotonic()
    with pytest.raises(LLMError, match=r"no complete answer within 0\.8 s"):
        client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert time.monotonic() - started < 2.5


def test_an_answer_within_the_deadline_is_read(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    fake_openai.push(_dripped_completion(0.001))
    verdict, _ = make_client(request_timeout_s=5.0).ask_json(
        PROMPT, Verdict, stage="judge", temperature=0.4
    )
    assert verdict.score == 7


def test_retries_stop_at_the_total_retry_budget(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, sleeps: list[float]
):
    fake_openai.default = Status(503, "overloaded", headers={"Retry-After": "0.3"})
    client = make_client(max_retries=50, retry_budget_s=1.0)
    with pytest.raises(LLMError, match="retries stopped at the 1 s budget") as caught:
        client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert sum(sleeps) <= 1.0
    assert 2 <= len(fake_openai.requests) <= 5
    assert f"gave up after {len(fake_openai.requests)} tries" in str(caught.value)


def test_a_password_in_the_base_url_reaches_no_file_and_no_error(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, run_dir: Path
):
    url = fake_openai.url.replace("http://", f"http://alice:{PASSWORD}@")
    echo = f"you sent {API_KEY} as alice:{PASSWORD}"
    fake_openai.push(f'{{"resemblance": "{echo}", "score": 7}}', Status(401, echo))
    client = make_client(base_url=url)
    assert PASSWORD not in repr(client)
    verdict, _ = client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.4)
    assert verdict.resemblance == echo  # the caller gets the answer as it came
    with pytest.raises(LLMError) as caught:
        client.ask_json(PROMPT, Verdict, stage="judge", temperature=0.0)

    shown = [str(caught.value), repr(caught.value.__cause__), str(caught.value.__context__)]
    for text in shown:
        assert PASSWORD not in text and API_KEY not in text
    files = [path for path in run_dir.rglob("*") if path.is_file()]
    assert {p.parent.name for p in files} >= {"llm", "cache"}
    for path in files:
        data = path.read_bytes()
        assert PASSWORD.encode() not in data and API_KEY.encode() not in data, path
        assert stat.S_IMODE(path.stat().st_mode) == 0o600, path


def test_a_bad_scheme_error_does_not_print_the_password():
    with pytest.raises(ConfigError) as caught:
        LLMClient(base_url=f"ftp://alice:{PASSWORD}@example.org/v1", api_key=API_KEY, env={})
    assert PASSWORD not in str(caught.value)
    assert "ftp://alice:[redacted]@example.org/v1" in str(caught.value)
    with pytest.raises(ConfigError) as caught:
        LLMClient(base_url=f"alice:{PASSWORD}@example.org", api_key=API_KEY, env={})
    assert PASSWORD not in str(caught.value)


def test_a_transcript_line_cut_mid_character_is_skipped_with_a_warning(run_dir: Path):
    path = run_dir / "llm" / "calls.jsonl"
    path.parent.mkdir(parents=True)
    whole = json.dumps({"stage": "judge", "response": "größer"}, ensure_ascii=False).encode()
    path.write_bytes(whole + b"\n" + whole[: whole.index("ö".encode()) + 1])
    with pytest.warns(UserWarning, match="line 2 is not a complete entry"):
        entries = read_transcript(run_dir)
    assert entries == [{"stage": "judge", "response": "größer"}]
