"""`agents/factory.py`: the layered model settings, the one server check, the agent choice."""

from __future__ import annotations

from pathlib import Path

import pytest

from idfra.agents.factory import (
    CONFIGURE_HINT,
    AgentKind,
    ModelSettings,
    build_agents,
    choose_agent,
    llm_client,
)
from idfra.config import DEFAULT_MODEL
from idfra.errors import ConfigError
from idfra.pipeline import RunConfig

NO_ENV: dict[str, str] = {}


def test_each_layer_overrides_the_one_below():
    file = {"model": "file-model", "base_url": "http://file/v1"}
    env = {"IDFRA_MODEL": "env-model", "OPENAI_BASE_URL": "http://env/v1"}
    assert ModelSettings.layered(environ=NO_ENV).model == DEFAULT_MODEL
    assert ModelSettings.layered(file=file, environ=NO_ENV).model == "file-model"
    from_env = ModelSettings.layered(file=file, environ=env)
    assert (from_env.model, from_env.base_url) == ("env-model", "http://env/v1")
    line = ModelSettings.layered(file=file, environ=env, command_line={"model": "cli-model"})
    assert (line.model, line.base_url) == ("cli-model", "http://env/v1")


def test_unset_and_empty_values_leave_the_layer_below():
    env = {"IDFRA_MODEL": "", "OPENAI_BASE_URL": "   "}
    settings = ModelSettings.layered(
        file={"model": "file-model"}, environ=env, command_line={"model": None}
    )
    assert settings.model == "file-model" and settings.base_url is None


def test_the_key_comes_from_the_environment_and_stays_secret():
    settings = ModelSettings.layered(environ={"OPENAI_API_KEY": "sk-secret-123"})
    assert settings.server_configured
    assert "sk-secret-123" not in repr(settings) + settings.model_dump_json()


def test_an_unknown_setting_is_a_config_error():
    with pytest.raises(ConfigError, match="modle"):
        ModelSettings.layered(environ=NO_ENV, file={"modle": "gpt-4o"})


@pytest.mark.parametrize(
    "env",
    [{"OPENAI_API_KEY": "sk-1"}, {"OPENAI_BASE_URL": "http://127.0.0.1:9/v1"}],
)
def test_a_key_or_a_base_url_configures_a_server(env):
    ModelSettings.layered(environ=env).require_server()
    assert choose_agent(None, ModelSettings.layered(environ=env)) is AgentKind.llm


def test_without_a_server_the_check_says_what_needs_one_and_how_to_configure():
    with pytest.raises(ConfigError) as raised:
        ModelSettings.layered(environ=NO_ENV).require_server("idfra evaluate recognition")
    message = str(raised.value)
    assert message.startswith("idfra evaluate recognition needs a model server")
    assert "OPENAI_API_KEY" in message and "--base-url" in message


def test_choice_without_a_server_is_offline_with_one_notice():
    notices: list[str] = []
    kind = choose_agent(None, ModelSettings.layered(environ=NO_ENV), notice=notices.append)
    assert kind is AgentKind.offline
    assert len(notices) == 1 and "offline" in notices[0]


def test_asking_for_llm_without_a_server_is_the_configure_hint():
    with pytest.raises(ConfigError) as raised:
        choose_agent(AgentKind.llm, ModelSettings.layered(environ=NO_ENV))
    assert str(raised.value) == CONFIGURE_HINT


def test_asking_for_offline_wins_over_a_configured_server():
    settings = ModelSettings.layered(environ={"OPENAI_API_KEY": "sk-1"})
    assert choose_agent(AgentKind.offline, settings) is AgentKind.offline


def test_llm_client_uses_the_settings(tmp_path: Path):
    settings = ModelSettings.layered(
        environ=NO_ENV, command_line={"model": "m-1", "base_url": "http://127.0.0.1:9/v1"}
    )
    client = llm_client(settings, tmp_path)
    assert client.model == "m-1" and client.base_url.startswith("http://127.0.0.1:9")


def test_build_agents_follows_the_run_config(tmp_path: Path, monkeypatch):
    for name in ("OPENAI_API_KEY", "OPENAI_BASE_URL", "IDFRA_MODEL"):
        monkeypatch.delenv(name, raising=False)
    offline = build_agents(RunConfig(target="giraffe", blockset="giraffe"), tmp_path)
    assert offline.kind == "offline"
    llm_config = RunConfig(target="giraffe", blockset="giraffe", agent="llm", model="m-2")
    with pytest.raises(ConfigError, match="needs a model server"):
        build_agents(llm_config, tmp_path)
    served = llm_config.model_copy(update={"base_url": "http://127.0.0.1:9/v1"})
    assert build_agents(served, tmp_path).kind == "llm"
