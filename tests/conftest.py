"""Fixtures shared by every test package."""

from __future__ import annotations

import os
from collections.abc import Iterator

import pytest

from tests.fake_openai_server import FakeOpenAIServer

# session fixtures shared by several test packages: one Chromium, one set of real runs
pytest_plugins = ("tests.browser", "tests.shared_runs", "tests.report.runs")


@pytest.hookimpl(optionalhook=True)
def pytest_xdist_make_scheduler(config: pytest.Config, log: object) -> object | None:
    """``--dist loadgroup``: a file with a module-scoped fixture is one unit, any other test
    one of its own (`tests.scheduling`)."""
    if config.getvalue("dist") != "loadgroup":
        return None
    from tests.scheduling import FileOrTestScheduling

    return FileOrTestScheduling(config, log)


def pytest_collection_modifyitems(items: list[pytest.Item]) -> None:
    """Under xdist, every worker collects the slow tests first (`tests.scheduling`)."""
    if os.environ.get("PYTEST_XDIST_WORKER") is not None:
        from tests.scheduling import slow_first

        slow_first(items)


@pytest.fixture(scope="session", autouse=True)
def _session_lessons_in_tmp(tmp_path_factory: pytest.TempPathFactory) -> Iterator[None]:
    """Session fixtures (real runs made once) write no lessons to the user's database either."""
    folder = tmp_path_factory.mktemp("session-lessons")
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("IDFRA_LESSONS", str(folder / "lessons.sqlite"))
        yield


@pytest.fixture(autouse=True)
def _lessons_in_tmp(
    tmp_path_factory: pytest.TempPathFactory, monkeypatch: pytest.MonkeyPatch
) -> None:
    """No test reads or writes the user's lessons database."""
    folder = tmp_path_factory.mktemp("lessons")
    monkeypatch.setenv("IDFRA_LESSONS", str(folder / "lessons.sqlite"))


@pytest.fixture
def fake_openai() -> Iterator[FakeOpenAIServer]:
    """A running scripted Chat Completions server on 127.0.0.1 (see tests/fake_openai_server.py).

    Script it with `fake_openai.push(...)` or by setting `fake_openai.default` to a callable.
    """
    with FakeOpenAIServer() as server:
        yield server


@pytest.fixture
def equilibrium_solves(monkeypatch: pytest.MonkeyPatch) -> list[int]:
    """The block count of every equilibrium LP (``statics._least_residual``) solved from now on."""
    import idfra.statics as statics

    solved: list[int] = []
    least_residual = statics._least_residual

    def counted(blocks, wrenches, gravity):  # type: ignore[no-untyped-def]
        solved.append(len(blocks))
        return least_residual(blocks, wrenches, gravity)

    monkeypatch.setattr(statics, "_least_residual", counted)
    return solved
