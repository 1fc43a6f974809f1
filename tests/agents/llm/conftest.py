"""Fixtures of the LLM agent tests: the giraffe set, a context and a client on the local server."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.agents.base import (
    Context,
)
from idfra.blocks import load_blockset
from idfra.llm import LLMClient
from tests.fake_openai_server import FakeOpenAIServer


@pytest.fixture
def blockset():
    return load_blockset("giraffe")


@pytest.fixture
def ctx(blockset, tmp_path: Path) -> Context:
    return Context(target="giraffe", blockset=blockset, work_dir=tmp_path)


@pytest.fixture
def client(fake_openai: FakeOpenAIServer, tmp_path: Path):
    with LLMClient(
        base_url=fake_openai.url, api_key="sk-test", run_dir=tmp_path / "run", env={}
    ) as made:
        yield made
