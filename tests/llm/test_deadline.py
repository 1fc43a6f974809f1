"""One deadline per HTTP request, however the server spaces its bytes."""

from __future__ import annotations

import time

import httpx2
import pytest

from idfra.llm.deadline import DeadlineTransport
from tests.fake_openai_server import FakeOpenAIServer, Raw


def _post(server: FakeOpenAIServer, total_s: float) -> httpx2.Response:
    with httpx2.Client(transport=DeadlineTransport(total_s), timeout=5.0) as client:
        return client.post(f"{server.url}/chat/completions", json={})


def test_a_slow_drip_is_cut_at_the_deadline(fake_openai: FakeOpenAIServer):
    fake_openai.push(Raw(b"x" * 40, drip_s=0.1, drip_bytes=1))  # 4 s, never 5 s of silence
    started = time.monotonic()
    with pytest.raises(httpx2.TimeoutException):
        _post(fake_openai, total_s=0.6)
    assert time.monotonic() - started < 1.5


def test_an_answer_inside_the_deadline_arrives_whole(fake_openai: FakeOpenAIServer):
    fake_openai.push(Raw(b"y" * 20, drip_s=0.01, drip_bytes=4))
    response = _post(fake_openai, total_s=3.0)
    assert response.status_code == 200 and response.content == b"y" * 20
