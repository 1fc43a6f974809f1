"""One OpenAI-compatible server: chat completion requests with bounded retries.

Every request has a total deadline (connect, send and read together), every retry a
backoff that honours `Retry-After`, and all the retries of one request a total time budget.
What fails ends in an `LLMError` whose cause is a `ServerFault` with secrets redacted.
"""

from __future__ import annotations

import time
from collections.abc import Callable, Mapping
from contextlib import AbstractContextManager, nullcontext
from typing import Any
from urllib.parse import urlsplit

import httpx2
import openai

from idfra.config import LLM_LOCAL_API_KEY
from idfra.errors import ConfigError, LLMError
from idfra.llm.deadline import DeadlineTransport
from idfra.llm.retry import (
    RETRY_AFTER_STATUSES,
    Backoff,
    SharedPause,
    retry_after_seconds,
    retryable,
)
from idfra.llm.secrets import Redactor, redact_url
from idfra.llm.wire import (
    Completion,
    MalformedCompletion,
    ServerFault,
    error_detail,
    parse_completion,
)

FORMAT_WORDS = (
    "response_format",
    "response format",
    "json_schema",
    "json schema",
    "json_object",
    "structured",
    "guided",
    "grammar",
)


class FormatRejected(Exception):
    """The server refused the response_format it was sent."""


class TemperatureRejected(Exception):
    """The server (e.g. a reasoning model) refused the temperature it was sent."""


def server_address(
    base_url: str | None, api_key: str | None, env: Mapping[str, str]
) -> tuple[str | None, str]:
    """The base URL (None: OpenAI's) and the key to send, from the arguments or `env`.

    Raises:
        ConfigError: neither a key nor a base URL, or a URL that is not http(s).
    """
    url = (base_url or env.get("OPENAI_BASE_URL", "")).strip() or None
    if url is not None and not is_http_url(url):
        raise ConfigError(f"base URL must start with http:// or https://, got {redact_url(url)!r}")
    key = (api_key or env.get("OPENAI_API_KEY", "")).strip()
    if not key:
        if url is None:
            raise ConfigError(
                "no model server configured: set OPENAI_API_KEY for OpenAI, or give a "
                "base URL (--base-url / OPENAI_BASE_URL) for a local server"
            )
        key = LLM_LOCAL_API_KEY
    return url, key


def is_http_url(url: str) -> bool:
    """Whether `url` is an http:// or https:// address (the only servers a client talks to)."""
    return _scheme(url) in ("http", "https")


def _scheme(url: str) -> str:
    try:
        return urlsplit(url).scheme
    except ValueError:
        return ""


class ChatServer:
    """The HTTP side of an `LLMClient`: one server, one key, bounded waits.

    Args:
        url: The base URL (None: OpenAI's); `endpoint` is its redacted form for messages.
        endpoint: The chat completions URL as messages show it (password redacted).
        key: The API key sent.
        timeout_s: The longest silence of the server (to connect, or between bytes).
        request_timeout_s: One request in all: connect, send and read.
        max_retries: Retries of one request.
        retry_budget_s: One request with all its retries and waits gives up after this.
        backoff: The waits between retries.
        redactor: Secrets blanked out of every message and cause.
        sleep: Waits between retries (tests pass a recorder).
        request_slot: Held around every request (a limit shared with other clients).
    """

    def __init__(
        self,
        *,
        url: str | None,
        endpoint: str,
        key: str,
        timeout_s: float,
        request_timeout_s: float,
        max_retries: int,
        retry_budget_s: float,
        backoff: Backoff,
        redactor: Redactor,
        sleep: Callable[[float], None] = time.sleep,
        request_slot: Callable[[], AbstractContextManager[object]] | None = None,
    ) -> None:
        self.endpoint = endpoint
        self.timeout_s = timeout_s
        self.request_timeout_s = request_timeout_s
        self.max_retries = max_retries
        self.retry_budget_s = retry_budget_s
        self.redactor = redactor
        self._backoff = backoff
        self._sleep = sleep
        self._request_slot = request_slot
        http_client = openai.DefaultHttpx2Client(
            transport=DeadlineTransport(request_timeout_s), timeout=timeout_s
        )
        self._sdk = openai.OpenAI(
            api_key=key, base_url=url, timeout=timeout_s, max_retries=0, http_client=http_client
        )

    def close(self) -> None:
        """Close the HTTP connections."""
        self._sdk.close()

    def send(self, request: dict[str, Any], stage: str) -> tuple[Completion, int]:
        """POST with bounded retries and a bounded total time; returns (completion, retries).

        Raises:
            LLMError: the server refused the request, or kept failing; its cause is a
                `ServerFault` with the last error, secrets redacted (never the SDK's error,
                which holds the raw request and answer).
        """
        problem = ""
        fault = ""
        delay = 0.0
        started = time.monotonic()
        tries = 0
        for retry in range(self.max_retries + 1):
            if retry:
                if time.monotonic() - started + delay > self.retry_budget_s:
                    problem += f" (retries stopped at the {self.retry_budget_s:g} s budget)"
                    break
                self._sleep(delay)
            tries += 1
            refused: LLMError | None = None
            held: object = None
            try:
                with self._request_slot() if self._request_slot else nullcontext() as held:
                    raw = self._sdk.chat.completions.with_raw_response.create(**request)
                    body = raw.content
                return parse_completion(body), retry
            except openai.APIStatusError as err:
                status = err.status_code
                detail = self.redactor.text(error_detail(err))
                fault = f"HTTP {status}: {detail}"
                if status in (400, 422):
                    lowered = detail.lower()
                    if "response_format" in request and any(w in lowered for w in FORMAT_WORDS):
                        raise FormatRejected(detail) from None
                    if "temperature" in request and "temperature" in lowered:
                        raise TemperatureRejected(detail) from None
                if not retryable(status):
                    refused = LLMError(f"{stage}: HTTP {status} from {self.endpoint}: {detail}")
                else:
                    problem = f"HTTP {status}"
                    delay = self._backoff.delay(retry, status, err.response.headers)
                    asked = retry_after_seconds(err.response.headers)
                    asked_to_wait = status in RETRY_AFTER_STATUSES and asked is not None
                    if asked_to_wait and isinstance(held, SharedPause):
                        held.pause(delay)  # every sharer of the limit waits, not this one only
            except (openai.APITimeoutError, httpx2.TimeoutException):
                problem = (
                    f"no complete answer within {self.request_timeout_s:g} s "
                    f"(or {self.timeout_s:g} s of silence)"
                )
                fault = problem
                delay = self._backoff.delay(retry)
            except (openai.APIConnectionError, httpx2.TransportError) as err:
                cause = err.__cause__ or err
                problem = f"connection failed ({type(cause).__name__})"
                fault = self.redactor.text(f"{problem}: {cause}")
                delay = self._backoff.delay(retry)
            except MalformedCompletion as err:
                problem = self.redactor.text(f"an answer that is not a chat completion ({err})")
                fault = problem
                delay = self._backoff.delay(retry)
            if refused is not None:
                raise refused from ServerFault(fault)
        raise LLMError(
            f"{stage}: {problem} from {self.endpoint}; gave up after {tries} "
            f"{'try' if tries == 1 else 'tries'}"
        ) from ServerFault(fault)
