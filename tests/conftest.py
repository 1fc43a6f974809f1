"""Fixtures shared by every test package."""

from __future__ import annotations

from collections.abc import Iterator

import pytest

from tests.browser import browser  # noqa: F401  (one headless Chromium for the whole session)
from tests.fake_openai_server import FakeOpenAIServer


@pytest.fixture
def fake_openai() -> Iterator[FakeOpenAIServer]:
    """A running scripted Chat Completions server on 127.0.0.1 (see tests/fake_openai_server.py).

    Script it with `fake_openai.push(...)` or by setting `fake_openai.default` to a callable.
    """
    with FakeOpenAIServer() as server:
        yield server
