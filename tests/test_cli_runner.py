"""The tests' CLI runner: children get no model configuration, and never the user's lessons."""

from __future__ import annotations

import os
from pathlib import Path

import pytest

from tests.cli_runner import clean_env, idfra


def test_model_and_run_defaults_are_removed(monkeypatch: pytest.MonkeyPatch) -> None:
    monkeypatch.setenv("OPENAI_API_KEY", "sk-from-the-shell")
    monkeypatch.setenv("OPENAI_BASE_URL", "http://127.0.0.1:9/v1")
    monkeypatch.setenv("IDFRA_MODEL", "gpt-4o-mini")
    env = clean_env({"IDFRA_SEED": "3"})
    assert "OPENAI_API_KEY" not in env and "OPENAI_BASE_URL" not in env
    assert "IDFRA_MODEL" not in env and env["IDFRA_SEED"] == "3"


def test_the_sessions_lessons_file_is_kept_for_children() -> None:
    assert os.environ["IDFRA_LESSONS"] == clean_env()["IDFRA_LESSONS"]
    assert not Path(os.environ["IDFRA_LESSONS"]).is_relative_to(Path.home() / ".idfra")


def test_a_child_lists_the_sessions_lessons_file_not_the_users() -> None:
    done = idfra("lessons", "list", "--json")
    assert done.returncode == 0, done.stderr
    assert os.environ["IDFRA_LESSONS"] in done.stdout
