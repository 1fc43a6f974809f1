"""Which agents a run gets, and the model server the LLM agents talk to.

`ModelSettings` is the one home of the model server's configuration, layered as DESIGN §7
says: built-in defaults <- config file <- environment <- command line.  Every command that
needs a model server asks `ModelSettings.require_server`, so the check and its hint exist once.
"""

from __future__ import annotations

import os
from collections.abc import Callable, Mapping
from contextlib import AbstractContextManager
from pathlib import Path
from typing import TYPE_CHECKING, Any

from pydantic import BaseModel, ConfigDict, Field, SecretStr, ValidationError, field_validator

from idfra.config import (
    DEFAULT_MODEL,
    LLM_REQUEST_TIMEOUT_S,
    MODEL_ENV,
    OPENAI_API_KEY_ENV,
    OPENAI_BASE_URL_ENV,
    REQUEST_TIMEOUT_ENV,
    AgentKind,
)
from idfra.errors import ConfigError
from idfra.llm.secrets import REDACTED, redact_url

if TYPE_CHECKING:
    from idfra.agents.base import Agents
    from idfra.agents.llm.side_by_side import SideBySide
    from idfra.lessons import LessonStore
    from idfra.llm import LLMClient
    from idfra.pipeline import RunConfig

SERVER_HINT = (
    f"set {OPENAI_API_KEY_ENV} (OpenAI), or pass --base-url / set {OPENAI_BASE_URL_ENV} "
    "for an OpenAI-compatible server (vLLM, Ollama, LM Studio, ...)"
)
CONFIGURE_HINT = f"--agent llm needs a model server: {SERVER_HINT}"
OFFLINE_NOTICE = (
    f"no {OPENAI_API_KEY_ENV} or base URL configured: using the offline (rule-based) agents"
)

__all__ = [
    "CONFIGURE_HINT",
    "SERVER_HINT",
    "AgentKind",
    "ModelSettings",
    "build_agents",
    "choose_agent",
    "llm_client",
]

# settings field -> the environment variable that sets it
SETTINGS_ENV: dict[str, str] = {
    "api_key": OPENAI_API_KEY_ENV,
    "base_url": OPENAI_BASE_URL_ENV,
    "model": MODEL_ENV,
    "request_timeout_s": REQUEST_TIMEOUT_ENV,
}


class ModelSettings(BaseModel):
    """The model server and model the LLM agents use. The key is a secret: never written out."""

    model_config = ConfigDict(frozen=True, extra="forbid")

    model: str = DEFAULT_MODEL
    base_url: str | None = None
    api_key: SecretStr | None = None
    request_timeout_s: float = Field(default=LLM_REQUEST_TIMEOUT_S, gt=0, allow_inf_nan=False)

    @field_validator("model", "base_url", mode="before")
    @classmethod
    def _blank_is_unset(cls, value: Any) -> Any:
        return None if isinstance(value, str) and not value.strip() else value

    @field_validator("model", mode="before")
    @classmethod
    def _default_model(cls, value: Any) -> Any:
        return DEFAULT_MODEL if value is None else value

    @classmethod
    def layered(
        cls,
        *,
        file: Mapping[str, Any] | None = None,
        environ: Mapping[str, str] | None = None,
        command_line: Mapping[str, Any] | None = None,
    ) -> ModelSettings:
        """Defaults <- ``file`` <- ``environ`` (``os.environ`` if None) <- ``command_line``.

        A layer's value of None (or an empty environment variable) leaves the one below.
        """
        env = os.environ if environ is None else environ
        values: dict[str, Any] = {}
        for layer in (
            file or {},
            {field: env.get(name) for field, name in SETTINGS_ENV.items()},
            command_line or {},
        ):
            for key, value in layer.items():
                if key not in cls.model_fields:
                    raise ConfigError(f"unknown model setting {key!r}")
                if value is not None and value != "":
                    values[key] = value
        try:
            return cls(**values)
        except ValidationError as exc:
            problems = "; ".join(
                f"{'.'.join(str(p) for p in e['loc'])}: {e['msg']}" for e in exc.errors()
            )
            raise ConfigError(f"model settings: {problems}") from None

    @property
    def server_configured(self) -> bool:
        """True when a key (OpenAI) or a base URL (any compatible server) is given."""
        return bool((self.api_key and self.api_key.get_secret_value().strip()) or self.base_url)

    def require_server(self, needs: str = "--agent llm") -> None:
        """Raise `ConfigError` naming ``needs`` and how to configure a server, if none is."""
        if not self.server_configured:
            raise ConfigError(f"{needs} needs a model server: {SERVER_HINT}")


def choose_agent(
    requested: AgentKind | None,
    settings: ModelSettings,
    *,
    notice: Any = None,
) -> AgentKind:
    """The agent kind: as asked, or llm when a server is configured, else offline.

    Args:
        requested: The kind the user asked for, or None to choose.
        settings: The model server settings.
        notice: Called with one line when the offline agents are chosen for lack of a server.
    """
    if requested is AgentKind.llm:
        settings.require_server()
    if requested is not None:
        return requested
    if settings.server_configured:
        return AgentKind.llm
    if notice is not None:
        notice(OFFLINE_NOTICE)
    return AgentKind.offline


def llm_client(
    settings: ModelSettings,
    run_dir: Path | None,
    needs: str = "--agent llm",
    request_slot: Callable[[], AbstractContextManager[object]] | None = None,
) -> LLMClient:
    """One `LLMClient` on the configured server, after the one server check.

    ``request_slot`` is held around each request (a limit shared with other clients).
    """
    from idfra.llm import LLMClient

    settings.require_server(needs)
    return LLMClient(
        model=settings.model,
        base_url=settings.base_url,
        api_key=settings.api_key.get_secret_value() if settings.api_key else None,
        run_dir=run_dir,
        request_timeout_s=settings.request_timeout_s,
        request_slot=request_slot,
    )


def run_base_url(stored: str | None, server: ModelSettings) -> str | None:
    """The base URL to use for a run whose config.json holds `stored`.

    config.json keeps a URL's password redacted; the full URL must come again from the
    command line or the environment (`server`), and must be the one the run used.

    Raises:
        ConfigError: the stored URL had a password and no matching URL was given.
    """
    if stored is None or REDACTED not in stored:
        return stored
    if server.base_url is not None and redact_url(server.base_url) == stored:
        return server.base_url
    raise ConfigError(
        f"this run's base URL {stored} had a password, which is not stored: give the URL "
        f"again with --base-url or {OPENAI_BASE_URL_ENV}"
    )


def build_agents(
    config: RunConfig,
    run_dir: Path,
    server: ModelSettings | None = None,
    lessons: LessonStore | None = None,
    request_slot: Callable[[], AbstractContextManager[object]] | None = None,
    side_by_side: SideBySide | None = None,
) -> Agents:
    """The agents a run config asks for (LLM agents share one client per run).

    The config's model and base URL win; the key (and a base URL's password) come from
    `server` or the environment, never from disk.

    Args:
        server: the model server settings of this command (for a password and the key).
        lessons: the lessons database the agents read (None: no lessons).
        request_slot: see `llm_client`.
        side_by_side: how many independent asks go to the server at once (None: one).
    """
    if config.agent == AgentKind.offline:
        from idfra.agents.offline import offline_agents

        return offline_agents(seed=config.seed, lessons=lessons)
    from idfra.agents.llm import llm_agents
    from idfra.agents.llm.side_by_side import ONE_AT_A_TIME

    server = server or ModelSettings.layered()
    settings = server.model_copy(
        update={
            "model": config.model or server.model,
            "base_url": run_base_url(config.base_url, server)
            if config.base_url
            else server.base_url,
        }
    )
    return llm_agents(
        llm_client(settings, run_dir, request_slot=request_slot),
        build_facts=config.build_facts,
        snap=config.snap,
        image_detail=config.image_detail,
        max_keyframes=config.max_keyframes,
        lessons=lessons,
        side_by_side=side_by_side or ONE_AT_A_TIME,
    )
