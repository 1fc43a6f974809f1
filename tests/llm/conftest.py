"""Fixtures of the LLM tests: a client wired to the fake server, with recorded waits."""

from __future__ import annotations

import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

import pytest
from pydantic import BaseModel

from idfra.llm import LLMClient
from tests.fake_openai_server import FakeOpenAIServer

API_KEY = "sk-test-4f1d9a7c0e2b8d6f3a5c"  # must never reach a file
VALID = '{"resemblance": "a tall neck", "score": 7, "suggestions": ["longer legs"]}'


class Verdict(BaseModel):
    """A small Judge-like answer schema."""

    resemblance: str
    score: int
    suggestions: list[str] = []


@pytest.fixture
def run_dir(tmp_path: Path) -> Path:
    return tmp_path / "run"


@pytest.fixture
def sleeps() -> list[float]:
    """Every wait the client asked for, in order."""
    return []


@pytest.fixture
def make_client(
    fake_openai: FakeOpenAIServer, run_dir: Path, sleeps: list[float]
) -> Callable[..., LLMClient]:
    """Build a client for the fake server: tiny backoffs, recorded sleeps, no environment."""
    clients: list[LLMClient] = []

    def sleep(seconds: float) -> None:
        sleeps.append(seconds)
        time.sleep(seconds)

    def make(**overrides: Any) -> LLMClient:
        options: dict[str, Any] = {
            "base_url": fake_openai.url,
            "api_key": API_KEY,
            "run_dir": run_dir,
            "timeout_s": 5.0,
            "backoff_base_s": 0.001,
            "backoff_max_s": 0.01,
            "retry_after_max_s": 1.0,
            "sleep": sleep,
            "env": {},
        }
        options.update(overrides)
        client = LLMClient(**options)
        clients.append(client)
        return client

    yield make
    for client in clients:
        client.close()
