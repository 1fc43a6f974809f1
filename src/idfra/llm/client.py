"""`LLMClient`: Chat Completions over any OpenAI-compatible server, with typed JSON answers.

`server.ChatServer` does the HTTP (bounded retries, deadlines); this client adds structured
outputs with fallbacks for servers that refuse them, re-asks carrying the validation error
(at the same temperature, see `answers`), usage and cost, a transcript line per call and a
per-run answer cache.
"""

from __future__ import annotations

import os
import threading
import time
from collections.abc import Callable, Mapping, Sequence
from contextlib import AbstractContextManager
from pathlib import Path
from typing import Any, TypeVar

from pydantic import BaseModel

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
from idfra.errors import ConfigError, LLMError
from idfra.llm.answers import (
    REASK_JSON,
    REASK_TEXT,
    AnswerRejected,
    InvalidAnswerError,
    describe_validation_error,
    parse_answer,
)
from idfra.llm.cache import CachedAnswer, ResponseCache, cache_key
from idfra.llm.calls import Answer, AskSpec, answer_entry, call_record, failure_entry
from idfra.llm.messages import Message, assistant_message, count_images, user_message
from idfra.llm.pricing import PriceOverrides, PriceTable
from idfra.llm.retry import Backoff, retry_after_seconds
from idfra.llm.secrets import Redactor, redact_url, url_secrets
from idfra.llm.server import ChatServer, FormatRejected, TemperatureRejected, server_address
from idfra.llm.transcript import CallUsage, Transcript
from idfra.llm.usage import CallRecord, ResponseFormatKind, Usage
from idfra.llm.wire import (
    Completion,
    ServerFault,
    format_request,
    parse_completion,
)

__all__ = [
    "AnswerRejected",
    "Completion",
    "InvalidAnswerError",
    "LLMClient",
    "ServerFault",
    "describe_validation_error",
    "parse_answer",
    "parse_completion",
    "retry_after_seconds",
]

T = TypeVar("T")
ModelT = TypeVar("ModelT", bound=BaseModel)

OPENAI_BASE_URL = "https://api.openai.com/v1"
JSON_FORMATS: tuple[ResponseFormatKind, ...] = ("json_schema", "json_object", "none")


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
        request_slot: Held around every HTTP request (a limit on requests in flight shared
            with other clients, processes or hosts); None: no limit.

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
        request_slot: Callable[[], AbstractContextManager[object]] | None = None,
    ) -> None:
        env = os.environ if env is None else env
        self.model = (model or DEFAULT_MODEL).strip()
        if not self.model:
            raise ConfigError("the model name is empty")
        url, key = server_address(base_url, api_key, env)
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
        self.server = ChatServer(
            url=url,
            endpoint=self.endpoint,
            key=key,
            timeout_s=timeout_s,
            request_timeout_s=request_timeout_s,
            max_retries=max_retries,
            retry_budget_s=retry_budget_s,
            backoff=Backoff(backoff_base_s, backoff_max_s, retry_after_max_s, seed),
            redactor=self.redactor,
            sleep=sleep,
            request_slot=request_slot,
        )
        self.transcript = Transcript(run_dir, redact=self.redactor) if run_dir else None
        self.cache = (
            ResponseCache(run_dir, redactor=self.redactor) if run_dir and use_cache else None
        )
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
        self.server.close()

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

        spec = AskSpec(stage, temperature, _sample_key(sample_key), max_tokens, schema)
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

        spec = AskSpec(stage, temperature, _sample_key(sample_key), max_tokens, None)
        return self._ask(messages, validate, spec)

    def _ask(
        self, messages: Sequence[Message], validate: Callable[[str], T], spec: AskSpec
    ) -> tuple[T, CallRecord]:
        conversation = [dict(message) for message in messages]
        spent = Usage()
        answer: Answer | None = None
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
            return value, call_record(self.model, spec, attempt, answer, None, all_cached, spent)
        assert answer is not None  # answer_attempts >= 1
        record = call_record(
            self.model, spec, self.answer_attempts, answer, error, all_cached, spent
        )
        raise InvalidAnswerError(
            f"{spec.stage}: no valid answer after {self.answer_attempts} attempts: {error}", record
        )

    def _complete(self, conversation: list[Message], spec: AskSpec, attempt: int) -> Answer:
        """One answer: replayed from the cache, else requested (with format fallbacks)."""
        started = time.perf_counter()
        while True:
            replayed = self._replay(conversation, spec)
            if replayed is not None:
                return replayed
            kind: ResponseFormatKind = JSON_FORMATS[self._format_index] if spec.schema else "text"
            request = self._request(conversation, kind, spec)
            try:
                completion, retries = self.server.send(request, spec.stage)
            except FormatRejected:
                with self._lock:
                    self._format_index = max(self._format_index, JSON_FORMATS.index(kind) + 1)
                continue
            except TemperatureRejected:
                self._send_temperature = False
                continue
            except LLMError as err:
                self._transcribe_failure(conversation, spec, attempt, str(err))
                raise
            latency_s = time.perf_counter() - started
            temperature_sent = "temperature" in request
            return self._received(
                completion, conversation, kind, spec, retries, temperature_sent, latency_s
            )

    def _replay(self, conversation: list[Message], spec: AskSpec) -> Answer | None:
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
            return Answer(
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
        spec: AskSpec,
        retries: int,
        temperature_sent: bool,
        latency_s: float,
    ) -> Answer:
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
        return Answer(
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
        self, conversation: list[Message], kind: ResponseFormatKind, spec: AskSpec
    ) -> dict[str, Any]:
        request: dict[str, Any] = {"model": self.model, "messages": conversation}
        if self._send_temperature:
            request["temperature"] = spec.temperature
        if spec.max_tokens is not None:
            request["max_tokens"] = spec.max_tokens
        response_format = format_request(kind, spec.schema)
        if response_format is not None:
            request["response_format"] = response_format
        return request

    def _key(self, conversation: list[Message], kind: ResponseFormatKind, spec: AskSpec) -> str:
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

    def _transcribe(
        self,
        conversation: list[Message],
        spec: AskSpec,
        attempt: int,
        answer: Answer,
        error: str | None,
    ) -> None:
        if self.transcript is not None:
            messages = self.transcript.externalize(conversation)
            self.transcript.record(answer_entry(self.model, spec, attempt, answer, error, messages))

    def _transcribe_failure(
        self, conversation: list[Message], spec: AskSpec, attempt: int, error: str
    ) -> None:
        if self.transcript is not None:
            kind: ResponseFormatKind = JSON_FORMATS[self._format_index] if spec.schema else "text"
            entry = failure_entry(
                self.model,
                spec,
                attempt,
                response_format=kind,
                temperature_sent=self._send_temperature,
                messages=self.transcript.externalize(conversation),
                error=error,
            )
            self.transcript.record(entry)


def _sample_key(value: str | int | None) -> str | None:
    return None if value is None else str(value)
