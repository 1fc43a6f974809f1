"""`LLMClient`: Chat Completions over any OpenAI-compatible server, with typed JSON answers.

The official SDK does the HTTP (its own retries off); this client adds bounded retries with
backoff that honour `Retry-After`, structured outputs with fallbacks for servers that refuse
them, re-asks carrying the validation error (at the same temperature), usage and cost, a
transcript line per call and a per-run answer cache.
"""

from __future__ import annotations

import json
import os
import random
import re
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass
from datetime import UTC, datetime
from email.utils import parsedate_to_datetime
from pathlib import Path
from typing import Any, TypeVar
from urllib.parse import urlsplit

import httpx2
import openai
from pydantic import BaseModel, ValidationError

from idfra.config import (
    DEFAULT_MODEL,
    LLM_ANSWER_ATTEMPTS,
    LLM_BACKOFF_BASE_S,
    LLM_BACKOFF_MAX_S,
    LLM_LOCAL_API_KEY,
    LLM_MAX_RETRIES,
    LLM_REQUEST_TIMEOUT_S,
    LLM_RETRY_AFTER_MAX_S,
    LLM_RETRY_BUDGET_S,
    LLM_TIMEOUT_S,
)
from idfra.errors import ConfigError, LLMAnswerError, LLMError
from idfra.llm.cache import CachedAnswer, ResponseCache, cache_key
from idfra.llm.deadline import DeadlineTransport
from idfra.llm.jsonparse import JSONExtractError, json_candidates
from idfra.llm.messages import Message, assistant_message, count_images, user_message
from idfra.llm.pricing import PriceOverrides, PriceTable
from idfra.llm.secrets import Redactor, redact_url, url_secrets
from idfra.llm.transcript import CallUsage, Transcript, TranscriptEntry
from idfra.llm.usage import CallRecord, ResponseFormatKind, Usage

T = TypeVar("T")
ModelT = TypeVar("ModelT", bound=BaseModel)

OPENAI_BASE_URL = "https://api.openai.com/v1"
JSON_FORMATS: tuple[ResponseFormatKind, ...] = ("json_schema", "json_object", "none")
RETRY_AFTER_STATUSES = frozenset({429, 503})
_FORMAT_WORDS = (
    "response_format",
    "response format",
    "json_schema",
    "json schema",
    "json_object",
    "structured",
    "guided",
    "grammar",
)
_SCHEMA_NAME = re.compile(r"[^A-Za-z0-9_-]")
MAX_ERROR_DETAIL_CHARS = 300
MAX_SCHEMA_PROBLEMS = 8
REASK_JSON = (
    "Your previous answer could not be used: {error}\n"
    "Answer again with only the corrected JSON, nothing else."
)
REASK_TEXT = "Your previous answer was empty. Please answer the request above."


class InvalidAnswerError(LLMAnswerError):
    """No valid answer after the allowed re-asks; `record` holds what the attempts cost."""

    def __init__(self, message: str, record: CallRecord) -> None:
        super().__init__(message)
        self.record = record


class AnswerRejected(ValueError):
    """An answer failed to parse or validate; the message is what goes back to the model."""


class _FormatRejected(Exception):
    """The server refused the response_format it was sent."""


class _TemperatureRejected(Exception):
    """The server (e.g. a reasoning model) refused the temperature it was sent."""


class ServerFault(Exception):
    """What a failed request left behind (its error, secrets redacted): an LLMError's cause."""


class _MalformedCompletion(Exception):
    """An HTTP 200 whose body is not a chat completion (an HTML page, `[]`, not JSON)."""


class _WireMessage(BaseModel):
    content: str | None = None
    refusal: str | None = None


class _WireChoice(BaseModel):
    message: _WireMessage | None = None
    finish_reason: str | None = None


class _WireUsage(BaseModel):
    prompt_tokens: int | None = None
    completion_tokens: int | None = None


class Completion(BaseModel):
    """The parts of a chat.completion object this client reads, validated."""

    choices: list[_WireChoice]
    usage: _WireUsage | None = None
    model: str | None = None

    @property
    def input_tokens(self) -> int:
        return max(0, (self.usage.prompt_tokens or 0) if self.usage else 0)

    @property
    def output_tokens(self) -> int:
        return max(0, (self.usage.completion_tokens or 0) if self.usage else 0)


@dataclass(frozen=True)
class _AskSpec:
    """What one ask_json / ask_text call asks for."""

    stage: str
    temperature: float
    sample_key: str | None
    max_tokens: int | None
    schema: type[BaseModel] | None  # None: free text


@dataclass
class _Answer:
    text: str
    finish_reason: str | None
    served_model: str | None
    kind: ResponseFormatKind
    key: str | None
    cached: bool
    usage: Usage
    call_usage: CallUsage
    http_retries: int
    temperature_sent: bool


class LLMClient:
    """A Chat Completions client for one model on one server; safe to share between threads.

    Args:
        model: Model name (default `config.DEFAULT_MODEL`).
        base_url: Server URL such as "http://localhost:11434/v1"; else `OPENAI_BASE_URL`, else
            OpenAI's.
        api_key: Else `OPENAI_API_KEY`; a server given by URL alone gets a dummy key.
        run_dir: Where the transcript (`llm/calls.jsonl`) and the cache (`llm/cache/`) live;
            None keeps neither.
        use_cache: Replay answers stored in `run_dir` (a resumed run) and store new ones.
        timeout_s: The longest silence of the server (to connect, or between bytes).
        request_timeout_s: One HTTP request in all, connect, send and read together.
        max_retries: Retries of one request after 429, 5xx, a timeout, a connection error or
            an answer that is not a chat completion.
        retry_budget_s: One request with all its retries and waits gives up after this.
        backoff_base_s, backoff_max_s: Exponential backoff (with jitter) between retries.
        retry_after_max_s: Longest `Retry-After` honoured.
        answer_attempts: Answers asked for before giving up (1 + re-asks).
        prices: A `PriceTable`, or overrides of the default one.
        seed: Seeds the backoff jitter.
        sleep: Waits between retries (tests pass a recorder).
        env: Environment to read (default `os.environ`).

    Raises:
        ConfigError: neither a key nor a base URL, or a malformed base URL.
    """

    def __init__(
        self,
        *,
        model: str | None = None,
        base_url: str | None = None,
        api_key: str | None = None,
        run_dir: Path | None = None,
        use_cache: bool = True,
        timeout_s: float = LLM_TIMEOUT_S,
        request_timeout_s: float = LLM_REQUEST_TIMEOUT_S,
        max_retries: int = LLM_MAX_RETRIES,
        retry_budget_s: float = LLM_RETRY_BUDGET_S,
        backoff_base_s: float = LLM_BACKOFF_BASE_S,
        backoff_max_s: float = LLM_BACKOFF_MAX_S,
        retry_after_max_s: float = LLM_RETRY_AFTER_MAX_S,
        answer_attempts: int = LLM_ANSWER_ATTEMPTS,
        prices: PriceTable | PriceOverrides | None = None,
        seed: int = 0,
        sleep: Callable[[float], None] = time.sleep,
        env: Mapping[str, str] | None = None,
    ) -> None:
        env = os.environ if env is None else env
        self.model = (model or DEFAULT_MODEL).strip()
        if not self.model:
            raise ConfigError("the model name is empty")
        url = (base_url or env.get("OPENAI_BASE_URL", "")).strip() or None
        if url is not None and _scheme(url) not in ("http", "https"):
            raise ConfigError(
                f"base URL must start with http:// or https://, got {redact_url(url)!r}"
            )
        key = (api_key or env.get("OPENAI_API_KEY", "")).strip()
        if not key:
            if url is None:
                raise ConfigError(
                    "no model server configured: set OPENAI_API_KEY for OpenAI, or give a "
                    "base URL (--base-url / OPENAI_BASE_URL) for a local server"
                )
            key = LLM_LOCAL_API_KEY
        if not timeout_s > 0 or not request_timeout_s > 0:
            raise ConfigError(
                f"the request timeouts must be positive, got {timeout_s} and {request_timeout_s}"
            )
        if max_retries < 0 or answer_attempts < 1 or not retry_budget_s >= 0:
            raise ConfigError(
                f"need max_retries >= 0, answer_attempts >= 1 and retry_budget_s >= 0; got "
                f"{max_retries}, {answer_attempts}, {retry_budget_s}"
            )
        self.base_url = redact_url(url or OPENAI_BASE_URL)
        self.endpoint = f"{self.base_url.rstrip('/')}/chat/completions"
        self.timeout_s = timeout_s
        self.request_timeout_s = request_timeout_s
        self.max_retries = max_retries
        self.retry_budget_s = retry_budget_s
        self.backoff_base_s = backoff_base_s
        self.backoff_max_s = backoff_max_s
        self.retry_after_max_s = retry_after_max_s
        self.answer_attempts = answer_attempts
        self.prices = prices if isinstance(prices, PriceTable) else PriceTable(prices, env=env)
        secrets = [key] if key != LLM_LOCAL_API_KEY else []
        self.redactor = Redactor([*secrets, *url_secrets(url)])
        http_client = openai.DefaultHttpx2Client(
            transport=DeadlineTransport(request_timeout_s), timeout=timeout_s
        )
        self._sdk = openai.OpenAI(
            api_key=key, base_url=url, timeout=timeout_s, max_retries=0, http_client=http_client
        )
        self.transcript = Transcript(run_dir, redact=self.redactor) if run_dir else None
        self.cache = (
            ResponseCache(run_dir, redactor=self.redactor) if run_dir and use_cache else None
        )
        self._sleep = sleep
        self._rng = random.Random(seed)
        self._lock = threading.Lock()
        self._usage = Usage()
        self._format_index = 0  # into JSON_FORMATS: the richest format this server accepts
        self._send_temperature = True

    def __repr__(self) -> str:
        return f"LLMClient(model={self.model!r}, base_url={self.base_url!r})"

    def __enter__(self) -> LLMClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def close(self) -> None:
        """Close the HTTP connections."""
        self._sdk.close()

    @property
    def usage(self) -> Usage:
        """A snapshot of everything this client spent (subtract snapshots for a span)."""
        with self._lock:
            return self._usage.model_copy()

    @property
    def response_format(self) -> ResponseFormatKind:
        """The JSON response format this client currently asks for."""
        return JSON_FORMATS[self._format_index]

    def ask_json(
        self,
        messages: Sequence[Message],
        schema: type[ModelT],
        *,
        stage: str,
        temperature: float,
        sample_key: str | int | None = None,
        max_tokens: int | None = None,
    ) -> tuple[ModelT, CallRecord]:
        """Ask for a JSON answer and validate it as `schema`.

        An answer that does not parse or validate is sent back with the error, at the same
        temperature, up to `answer_attempts` answers in all.

        Args:
            messages: The conversation (OpenAI message dicts; see `idfra.llm.messages`).
            schema: The pydantic model the answer must validate as.
            stage: The agent stage ("judge", "position", ...), for transcript and cache.
            temperature: Sampling temperature.
            sample_key: Tells apart samples of the same request (e.g. the iteration index).
            max_tokens: Optional answer length limit.

        Raises:
            InvalidAnswerError: no valid answer after the allowed re-asks.
            LLMError: the server failed (after retries) or refused the request.
        """

        def validate(text: str) -> ModelT:
            return parse_answer(text, schema)

        spec = _AskSpec(stage, temperature, _sample_key(sample_key), max_tokens, schema)
        return self._ask(messages, validate, spec)

    def ask_text(
        self,
        messages: Sequence[Message],
        *,
        stage: str,
        temperature: float,
        sample_key: str | int | None = None,
        max_tokens: int | None = None,
    ) -> tuple[str, CallRecord]:
        """Ask for a free-text answer (re-asked only when empty). Arguments as `ask_json`."""

        def validate(text: str) -> str:
            if not text.strip():
                raise AnswerRejected("the answer is empty")
            return text

        spec = _AskSpec(stage, temperature, _sample_key(sample_key), max_tokens, None)
        return self._ask(messages, validate, spec)

    def _ask(
        self, messages: Sequence[Message], validate: Callable[[str], T], spec: _AskSpec
    ) -> tuple[T, CallRecord]:
        conversation = [dict(message) for message in messages]
        spent = Usage()
        answer: _Answer | None = None
        error = ""
        all_cached = True
        for attempt in range(1, self.answer_attempts + 1):
            answer = self._complete(conversation, spec, attempt)
            spent.add(answer.usage)
            all_cached = all_cached and answer.cached
            try:
                value = validate(answer.text)
            except AnswerRejected as rejected:
                error = str(rejected)
                if answer.finish_reason == "length":
                    error = f"the answer was cut off at the length limit; {error}"
                self._transcribe(conversation, spec, attempt, answer, error)
                reask = REASK_JSON.format(error=error) if spec.schema else REASK_TEXT
                conversation += [assistant_message(answer.text), user_message(reask)]
                continue
            self._transcribe(conversation, spec, attempt, answer, None)
            return value, self._record(spec, attempt, answer, None, all_cached, spent)
        assert answer is not None  # answer_attempts >= 1
        record = self._record(spec, self.answer_attempts, answer, error, all_cached, spent)
        raise InvalidAnswerError(
            f"{spec.stage}: no valid answer after {self.answer_attempts} attempts: {error}", record
        )

    def _complete(self, conversation: list[Message], spec: _AskSpec, attempt: int) -> _Answer:
        """One answer: replayed from the cache, else requested (with format fallbacks)."""
        started = time.perf_counter()
        while True:
            replayed = self._replay(conversation, spec)
            if replayed is not None:
                return replayed
            kind: ResponseFormatKind = JSON_FORMATS[self._format_index] if spec.schema else "text"
            request = self._request(conversation, kind, spec)
            try:
                completion, retries = self._send(request, spec.stage)
            except _FormatRejected:
                with self._lock:
                    self._format_index = max(self._format_index, JSON_FORMATS.index(kind) + 1)
                continue
            except _TemperatureRejected:
                self._send_temperature = False
                continue
            except LLMError as err:
                self._transcribe_failure(conversation, spec, attempt, err)
                raise
            latency_s = time.perf_counter() - started
            temperature_sent = "temperature" in request
            return self._received(
                completion, conversation, kind, spec, retries, temperature_sent, latency_s
            )

    def _replay(self, conversation: list[Message], spec: _AskSpec) -> _Answer | None:
        """A cached answer under the current format or any poorer one (adopting that one)."""
        if self.cache is None:
            return None
        kinds = JSON_FORMATS[self._format_index :] if spec.schema else ("text",)
        for kind in kinds:
            key = self._key(conversation, kind, spec)
            hit = self.cache.get(key)
            if hit is None:
                continue
            if spec.schema is not None:
                with self._lock:
                    self._format_index = max(self._format_index, JSON_FORMATS.index(kind))
            usage = Usage(cache_hits=1)
            self._account(usage)
            return _Answer(
                text=hit.text,
                finish_reason=hit.finish_reason,
                served_model=hit.served_model,
                kind=kind,
                key=key,
                cached=True,
                usage=usage,
                call_usage=CallUsage(),
                http_retries=0,
                temperature_sent=self._send_temperature,
            )
        return None

    def _received(
        self,
        completion: Completion,
        conversation: list[Message],
        kind: ResponseFormatKind,
        spec: _AskSpec,
        retries: int,
        temperature_sent: bool,
        latency_s: float,
    ) -> _Answer:
        """Account for, cache and unpack a server's completion."""
        choice = completion.choices[0] if completion.choices else None
        message = choice.message if choice is not None else None
        text = (message.content or "") if message is not None else ""
        if not text and message is not None and message.refusal:
            text = f"(refused: {message.refusal})"
        finish = choice.finish_reason if choice is not None else None
        tokens_in = completion.input_tokens
        tokens_out = completion.output_tokens
        served = completion.model or None
        cost, known = self.prices.cost(self.model, tokens_in, tokens_out)
        if not known and served:
            cost, known = self.prices.cost(served, tokens_in, tokens_out)
        usage = Usage(
            calls=1,
            input_tokens=tokens_in,
            output_tokens=tokens_out,
            cost_usd=cost,
            unpriced_calls=0 if known else 1,
            images_sent=count_images(conversation),
            latency_s=latency_s,
        )
        self._account(usage)
        key = None
        if self.cache is not None:
            key = self._key(conversation, kind, spec)
            self.cache.put(
                key,
                CachedAnswer(
                    text=text,
                    finish_reason=finish,
                    served_model=served,
                    input_tokens=tokens_in,
                    output_tokens=tokens_out,
                ),
            )
        return _Answer(
            text=text,
            finish_reason=finish,
            served_model=served,
            kind=kind,
            key=key,
            cached=False,
            usage=usage,
            call_usage=CallUsage(
                input_tokens=tokens_in, output_tokens=tokens_out, cost_usd=cost, price_known=known
            ),
            http_retries=retries,
            temperature_sent=temperature_sent,
        )

    def _request(
        self, conversation: list[Message], kind: ResponseFormatKind, spec: _AskSpec
    ) -> dict[str, Any]:
        request: dict[str, Any] = {"model": self.model, "messages": conversation}
        if self._send_temperature:
            request["temperature"] = spec.temperature
        if spec.max_tokens is not None:
            request["max_tokens"] = spec.max_tokens
        schema = spec.schema
        if kind == "json_schema" and schema is not None:
            request["response_format"] = {
                "type": "json_schema",
                "json_schema": {
                    "name": _SCHEMA_NAME.sub("_", schema.__name__)[:64] or "answer",
                    "schema": schema.model_json_schema(),
                    "strict": False,
                },
            }
        elif kind == "json_object":
            request["response_format"] = {"type": "json_object"}
        return request

    def _send(self, request: dict[str, Any], stage: str) -> tuple[Completion, int]:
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
            try:
                raw = self._sdk.chat.completions.with_raw_response.create(**request)
                return parse_completion(raw.content), retry
            except openai.APIStatusError as err:
                status = err.status_code
                detail = self.redactor.text(_error_detail(err))
                fault = f"HTTP {status}: {detail}"
                if status in (400, 422):
                    lowered = detail.lower()
                    if "response_format" in request and any(w in lowered for w in _FORMAT_WORDS):
                        raise _FormatRejected(detail) from None
                    if "temperature" in request and "temperature" in lowered:
                        raise _TemperatureRejected(detail) from None
                if not _retryable(status):
                    refused = LLMError(f"{stage}: HTTP {status} from {self.endpoint}: {detail}")
                else:
                    problem = f"HTTP {status}"
                    headers = err.response.headers if status in RETRY_AFTER_STATUSES else None
                    delay = self._retry_delay(retry, headers)
            except (openai.APITimeoutError, httpx2.TimeoutException):
                problem = (
                    f"no complete answer within {self.request_timeout_s:g} s "
                    f"(or {self.timeout_s:g} s of silence)"
                )
                fault = problem
                delay = self._backoff(retry)
            except (openai.APIConnectionError, httpx2.TransportError) as err:
                cause = err.__cause__ or err
                problem = f"connection failed ({type(cause).__name__})"
                fault = self.redactor.text(f"{problem}: {cause}")
                delay = self._backoff(retry)
            except _MalformedCompletion as err:
                problem = self.redactor.text(f"an answer that is not a chat completion ({err})")
                fault = problem
                delay = self._backoff(retry)
            if refused is not None:
                raise refused from ServerFault(fault)
        raise LLMError(
            f"{stage}: {problem} from {self.endpoint}; gave up after {tries} "
            f"{'try' if tries == 1 else 'tries'}"
        ) from ServerFault(fault)

    def _retry_delay(self, retry: int, headers: Mapping[str, str] | None) -> float:
        if headers is not None:
            wait = retry_after_seconds(headers)
            if wait is not None:
                return min(wait, self.retry_after_max_s)
        return self._backoff(retry)

    def _backoff(self, retry: int) -> float:
        with self._lock:
            jitter = self._rng.uniform(0.5, 1.0)
        return float(min(self.backoff_max_s, self.backoff_base_s * 2**retry) * jitter)

    def _key(self, conversation: list[Message], kind: ResponseFormatKind, spec: _AskSpec) -> str:
        return cache_key(
            model=self.model,
            stage=spec.stage,
            temperature=spec.temperature,
            messages=conversation,
            response_format=kind,
            sample_key=spec.sample_key,
            max_tokens=spec.max_tokens,
        )

    def _account(self, usage: Usage) -> None:
        with self._lock:
            self._usage.add(usage)

    def _record(
        self,
        spec: _AskSpec,
        attempts: int,
        answer: _Answer,
        error: str | None,
        cached: bool,
        spent: Usage,
    ) -> CallRecord:
        return CallRecord(
            stage=spec.stage,
            model=self.model,
            temperature=spec.temperature,
            sample_key=spec.sample_key,
            attempts=attempts,
            response_format=answer.kind,
            response_text=answer.text,
            ok=error is None,
            error=error,
            cached=cached,
            usage=spent,
        )

    def _transcribe(
        self,
        conversation: list[Message],
        spec: _AskSpec,
        attempt: int,
        answer: _Answer,
        error: str | None,
    ) -> None:
        if self.transcript is None:
            return
        self.transcript.record(
            TranscriptEntry(
                stage=spec.stage,
                model=self.model,
                served_model=answer.served_model,
                temperature=spec.temperature,
                temperature_sent=answer.temperature_sent,
                sample_key=spec.sample_key,
                attempt=attempt,
                response_format=answer.kind,
                messages=self.transcript.externalize(conversation),
                response=answer.text,
                finish_reason=answer.finish_reason,
                ok=error is None,
                error=error,
                usage=answer.call_usage,
                images_sent=answer.usage.images_sent,
                latency_s=answer.usage.latency_s,
                http_retries=answer.http_retries,
                cached=answer.cached,
                cache_key=answer.key,
            )
        )

    def _transcribe_failure(
        self, conversation: list[Message], spec: _AskSpec, attempt: int, err: LLMError
    ) -> None:
        if self.transcript is None:
            return
        self.transcript.record(
            TranscriptEntry(
                stage=spec.stage,
                model=self.model,
                temperature=spec.temperature,
                temperature_sent=self._send_temperature,
                sample_key=spec.sample_key,
                attempt=attempt,
                response_format=JSON_FORMATS[self._format_index] if spec.schema else "text",
                messages=self.transcript.externalize(conversation),
                ok=False,
                error=str(err),
            )
        )


def parse_completion(body: bytes) -> Completion:
    """A server's HTTP 200 body as a chat completion.

    Raises:
        _MalformedCompletion: the body is not JSON, or not a chat.completion object.
    """
    try:
        value = json.loads(body)
    except (ValueError, RecursionError):
        start = body[:40].decode("utf-8", "replace")
        raise _MalformedCompletion(f"not JSON: {' '.join(start.split())!r}") from None
    if not isinstance(value, dict):
        raise _MalformedCompletion(f"a JSON {type(value).__name__}, not an object")
    try:
        return Completion.model_validate(value)
    except ValidationError as err:
        raise _MalformedCompletion(describe_validation_error(err)) from None


def parse_answer(text: str, schema: type[ModelT]) -> ModelT:
    """The first JSON value in `text` that validates as `schema`.

    Raises:
        AnswerRejected: with a message fit to send back to the model.
    """
    try:
        values = json_candidates(text)
    except JSONExtractError as err:
        raise AnswerRejected(str(err)) from err
    first_error: ValidationError | None = None
    for value in values:
        try:
            return schema.model_validate(value)
        except ValidationError as err:
            first_error = first_error or err
    assert first_error is not None
    raise AnswerRejected(describe_validation_error(first_error))


def describe_validation_error(err: ValidationError) -> str:
    """A pydantic error as one line naming each wrong field."""
    problems = err.errors()
    parts = [
        f"{'.'.join(str(p) for p in problem['loc']) or '(top level)'}: {problem['msg']}"
        for problem in problems[:MAX_SCHEMA_PROBLEMS]
    ]
    if len(problems) > MAX_SCHEMA_PROBLEMS:
        parts.append(f"and {len(problems) - MAX_SCHEMA_PROBLEMS} more")
    return f"the JSON does not match the expected {err.title} schema: " + "; ".join(parts)


def retry_after_seconds(headers: Mapping[str, str], *, now: datetime | None = None) -> float | None:
    """Seconds a server asks to wait (`retry-after-ms`, `Retry-After` seconds or HTTP date)."""
    for name, scale in (("retry-after-ms", 0.001), ("retry-after", 1.0)):
        value = headers.get(name)
        if not value:
            continue
        try:
            return max(0.0, float(value) * scale)
        except ValueError:
            pass
        if scale == 1.0:
            try:
                when = parsedate_to_datetime(value)
            except (TypeError, ValueError, IndexError):
                return None
            if when.tzinfo is None:
                when = when.replace(tzinfo=UTC)
            return max(0.0, (when - (now or datetime.now(UTC))).total_seconds())
    return None


def _sample_key(value: str | int | None) -> str | None:
    return None if value is None else str(value)


def _retryable(status: int) -> bool:
    return status in (408, 409, 429) or status >= 500


def _error_detail(err: openai.APIStatusError) -> str:
    body = err.body
    if isinstance(body, dict):
        message = body.get("message") or body.get("error") or body
        detail = message if isinstance(message, str) else str(message)
    elif isinstance(body, str) and body:
        detail = body
    else:
        detail = err.message
    detail = " ".join(detail.split())
    if len(detail) > MAX_ERROR_DETAIL_CHARS:
        detail = detail[: MAX_ERROR_DETAIL_CHARS - 1] + "…"
    return detail


def _scheme(url: str) -> str:
    try:
        return urlsplit(url).scheme
    except ValueError:
        return ""
