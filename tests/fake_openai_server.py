"""A real HTTP server on 127.0.0.1 speaking the Chat Completions protocol, with scripted replies.

    with FakeOpenAIServer(['{"a": 1}', Status(429, headers={"Retry-After": "0.01"})]) as server:
        client = LLMClient(base_url=server.url, api_key="sk-test")
        ...
        assert server.requests[0]["temperature"] == 0.4

A reply is a `str` (the answer's text), a `Text` (text plus usage, finish reason, delay), a
`Status` (an HTTP error with headers and body), a `Raw` (any bytes under any status, optionally
dripped a few bytes at a time, for misbehaving servers), or a callable taking the request body and
returning one of those, for content-dependent scripting. Replies are served from the queue in
order; once it is empty the `default` reply answers (a callable default can script a whole run),
and without one the server answers 400 "no scripted reply left", which fails fast.
"""

from __future__ import annotations

import json
import threading
import time
from collections import deque
from collections.abc import Callable, Iterable, Mapping, Sequence
from dataclasses import dataclass, field
from http.server import BaseHTTPRequestHandler, ThreadingHTTPServer
from typing import Any

CHAT_PATHS = ("/v1/chat/completions", "/chat/completions")
CHARS_PER_TOKEN = 4  # the fake's token estimate when a reply does not script usage
IMAGE_TOKENS = 85  # what one low-detail image costs at OpenAI


@dataclass
class Text:
    """A successful chat.completion whose message content is `content`."""

    content: str
    prompt_tokens: int | None = None  # None: estimated from the request
    completion_tokens: int | None = None  # None: estimated from `content`
    finish_reason: str = "stop"
    model: str | None = None  # None: echo the requested model
    delay_s: float = 0.0  # wait before answering (to trigger client timeouts)


@dataclass
class Status:
    """An HTTP error: status, headers, and a JSON body (an OpenAI-style error by default)."""

    status: int
    message: str = ""
    headers: dict[str, str] = field(default_factory=dict)
    body: Any = None  # replaces the default {"error": {...}} body when given
    delay_s: float = 0.0


@dataclass
class Raw:
    """Exactly these bytes as the body, e.g. an HTML page or `[]` under HTTP 200.

    With `drip_s`, the body goes out `drip_bytes` at a time with that pause between chunks
    (a server that keeps a connection alive without ever finishing its answer).
    """

    body: bytes
    status: int = 200
    content_type: str = "application/json"
    drip_s: float = 0.0
    drip_bytes: int = 1


Served = Text | Status | Raw
Reply = str | Served | Callable[[dict[str, Any]], "str | Served"]


@dataclass
class Recorded:
    """One request the server received."""

    path: str
    headers: dict[str, str]  # names lower-cased
    body: dict[str, Any]
    at: float = 0.0  # time.monotonic() when it arrived
    client_port: int = 0  # the sender's TCP port (which process sent it: see tests/ray_cluster)


class FakeOpenAIServer:
    """A scripted Chat Completions server; a context manager that starts and stops itself.

    Args:
        replies: The scripted replies, served in order.
        default: Answers once the queue is empty (a callable scripts by request content).
    """

    def __init__(self, replies: Iterable[Reply] = (), *, default: Reply | None = None) -> None:
        self._queue: deque[Reply] = deque(replies)
        self.default = default
        self.received: list[Recorded] = []
        self._lock = threading.Lock()
        self._server: ThreadingHTTPServer | None = None
        self._thread: threading.Thread | None = None
        self.in_flight = 0  # chat requests being answered now
        self.max_in_flight = 0  # the most answered at once since start

    # -- scripting and inspection ---------------------------------------------------------
    def push(self, *replies: Reply) -> None:
        """Append replies to the queue."""
        with self._lock:
            self._queue.extend(replies)

    @property
    def pending(self) -> int:
        """Scripted replies not yet served."""
        with self._lock:
            return len(self._queue)

    @property
    def requests(self) -> list[dict[str, Any]]:
        """The JSON bodies of every chat request, in arrival order."""
        with self._lock:
            return [recorded.body for recorded in self.received]

    @property
    def url(self) -> str:
        """The base URL to hand a client ("http://127.0.0.1:PORT/v1")."""
        if self._server is None:
            raise RuntimeError("the fake server is not running; use it as a context manager")
        return f"http://127.0.0.1:{self._server.server_address[1]}/v1"

    # -- lifecycle --------------------------------------------------------------------------
    def start(self) -> FakeOpenAIServer:
        """Listen on a free port of 127.0.0.1 in a daemon thread."""
        handler = type("Handler", (_Handler,), {"fake": self})
        self._server = ThreadingHTTPServer(("127.0.0.1", 0), handler)
        self._server.daemon_threads = True
        self._thread = threading.Thread(
            target=self._server.serve_forever, kwargs={"poll_interval": 0.05}, daemon=True
        )
        self._thread.start()
        return self

    def stop(self) -> None:
        """Stop serving and close the socket."""
        if self._server is not None:
            self._server.shutdown()
            self._server.server_close()
            self._server = None
        if self._thread is not None:
            self._thread.join(timeout=5)
            self._thread = None

    def __enter__(self) -> FakeOpenAIServer:
        return self.start()

    def __exit__(self, *exc: object) -> None:
        self.stop()

    # -- serving ----------------------------------------------------------------------------
    def _next_reply(self, body: dict[str, Any]) -> Served:
        with self._lock:
            reply = self._queue.popleft() if self._queue else self.default
        if reply is None:
            return Status(400, "fake server: no scripted reply left")
        if callable(reply):
            reply = reply(body)
        return Text(reply) if isinstance(reply, str) else reply

    def _record(
        self, path: str, headers: dict[str, str], body: dict[str, Any], port: int = 0
    ) -> None:
        with self._lock:
            self.received.append(Recorded(path, headers, body, time.monotonic(), port))

    def _enter(self) -> None:
        with self._lock:
            self.in_flight += 1
            self.max_in_flight = max(self.max_in_flight, self.in_flight)

    def _leave(self) -> None:
        with self._lock:
            self.in_flight -= 1


class _Handler(BaseHTTPRequestHandler):
    fake: FakeOpenAIServer

    def log_message(self, format: str, *args: Any) -> None:
        """Quiet: tests read requests from the fake, not from stderr."""

    def do_POST(self) -> None:
        length = int(self.headers.get("Content-Length") or 0)
        raw = self.rfile.read(length)
        if self.path.split("?")[0] not in CHAT_PATHS:
            self._send(404, {"error": {"message": f"no route {self.path}", "type": "not_found"}})
            return
        try:
            body = json.loads(raw or b"{}")
        except json.JSONDecodeError:
            self._send(400, {"error": {"message": "body is not JSON", "type": "invalid_request"}})
            return
        headers = {name.lower(): value for name, value in self.headers.items()}
        self.fake._record(self.path, headers, body, self.client_address[1])
        self.fake._enter()
        self._entered = True
        try:
            self._answer(body)
        finally:
            self._leave_once()

    def _leave_once(self) -> None:
        """The request stops counting as in flight once its answer is about to be written: a
        client may send its next request as soon as it has read this one's answer."""
        if getattr(self, "_entered", False):
            self._entered = False
            self.fake._leave()

    def _answer(self, body: dict[str, Any]) -> None:
        reply = self.fake._next_reply(body)
        if isinstance(reply, Raw):
            self._send_raw(reply)
            return
        if reply.delay_s:
            time.sleep(reply.delay_s)
        if isinstance(reply, Status):
            payload = reply.body
            if payload is None:
                kind = "rate_limit" if reply.status == 429 else "invalid_request_error"
                payload = {"error": {"message": reply.message or "scripted error", "type": kind}}
            self._send(reply.status, payload, reply.headers)
        else:
            self._send(200, completion(body, reply))

    def _send(self, status: int, payload: Any, headers: dict[str, str] | None = None) -> None:
        data = json.dumps(payload).encode("utf-8")
        try:
            self.send_response(status)
            self.send_header("Content-Type", "application/json")
            self.send_header("Content-Length", str(len(data)))
            for name, value in (headers or {}).items():
                self.send_header(name, value)
            self.end_headers()
            self._leave_once()
            self.wfile.write(data)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (a timeout test)

    def _send_raw(self, reply: Raw) -> None:
        try:
            self.send_response(reply.status)
            self.send_header("Content-Type", reply.content_type)
            self.send_header("Content-Length", str(len(reply.body)))
            self.end_headers()
            if not reply.drip_s:
                self.wfile.write(reply.body)
                return
            for start in range(0, len(reply.body), reply.drip_bytes):
                self.wfile.write(reply.body[start : start + reply.drip_bytes])
                self.wfile.flush()
                time.sleep(reply.drip_s)
        except (BrokenPipeError, ConnectionResetError):
            pass  # the client gave up (a deadline test)


def completion(request: dict[str, Any], reply: Text) -> dict[str, Any]:
    """A chat.completion object answering `request` with `reply`."""
    prompt_tokens = reply.prompt_tokens
    if prompt_tokens is None:
        prompt_tokens = estimate_prompt_tokens(request)
    completion_tokens = reply.completion_tokens
    if completion_tokens is None:
        completion_tokens = max(1, len(reply.content) // CHARS_PER_TOKEN)
    return {
        "id": f"chatcmpl-fake-{time.monotonic_ns()}",
        "object": "chat.completion",
        "created": int(time.time()),
        "model": reply.model or request.get("model", "fake-model"),
        "choices": [
            {
                "index": 0,
                "message": {"role": "assistant", "content": reply.content},
                "finish_reason": reply.finish_reason,
            }
        ],
        "usage": {
            "prompt_tokens": prompt_tokens,
            "completion_tokens": completion_tokens,
            "total_tokens": prompt_tokens + completion_tokens,
        },
    }


def estimate_prompt_tokens(request: dict[str, Any]) -> int:
    """Characters of text / 4 plus a flat cost per image."""
    text = sum(len(t) for t in message_texts(request))
    return max(1, text // CHARS_PER_TOKEN + IMAGE_TOKENS * len(image_urls(request)))


# -- helpers for scripting by request content ----------------------------------------------
def by_temperature(
    routes: Mapping[float, Reply | Sequence[Reply]],
) -> Callable[[dict[str, Any]], str | Served]:
    """A reply that picks by the request's temperature (the paper fixes one per stage).

    A sequence is served in order and its last reply repeats; a temperature with no route, or
    a request without one, gets 400.
    """
    queues = {
        t: deque([r] if isinstance(r, str | Text | Status | Raw) or callable(r) else r)
        for t, r in routes.items()
    }
    lock = threading.Lock()

    def reply(request: dict[str, Any]) -> str | Served:
        temperature = request.get("temperature")
        with lock:
            queue = queues.get(temperature) if temperature is not None else None
            if not queue:
                return Status(400, f"fake server: no route for temperature {temperature}")
            chosen = queue.popleft() if len(queue) > 1 else queue[0]
        return chosen(request) if callable(chosen) else chosen

    return reply


def message_texts(request: dict[str, Any], role: str | None = None) -> list[str]:
    """Every text of the request's messages (of one role, if given), in order."""
    texts: list[str] = []
    for message in request.get("messages", []):
        if role is not None and message.get("role") != role:
            continue
        content = message.get("content")
        if isinstance(content, str):
            texts.append(content)
        elif isinstance(content, list):
            texts += [p.get("text", "") for p in content if p.get("type") == "text"]
    return texts


def last_user_text(request: dict[str, Any]) -> str:
    """The text of the request's last user message."""
    for message in reversed(request.get("messages", [])):
        if message.get("role") == "user":
            return "\n".join(message_texts({"messages": [message]}))
    return ""


def image_urls(request: dict[str, Any]) -> list[str]:
    """The URLs (data URLs) of every image part in the request."""
    return [
        part["image_url"]["url"]
        for message in request.get("messages", [])
        if isinstance(message.get("content"), list)
        for part in message["content"]
        if part.get("type") == "image_url"
    ]


def image_details(request: dict[str, Any]) -> list[str | None]:
    """The `detail` of every image part in the request."""
    return [
        part["image_url"].get("detail")
        for message in request.get("messages", [])
        if isinstance(message.get("content"), list)
        for part in message["content"]
        if part.get("type") == "image_url"
    ]


# -- a whole Blox-Net run, by request content (safe for concurrent runs) ------------------------
def bloxnet_replies(request: dict[str, Any]) -> str:
    """Every answer of an LLM Blox-Net giraffe run, chosen by the request alone: the design
    dialogue by its length (description, plan, order, positions), then guesses and the rating.
    The same request always gets the same answer, whatever runs beside it."""
    from tests.cli.test_baseline import design_dialogue, positions

    if request.get("temperature") == 0.5:
        dialogue = design_dialogue(positions(32.5))
        return dialogue[min(len(request.get("messages", [])) // 2 - 1, len(dialogue) - 1)]
    if "1 to 5" in last_user_text(request):
        return json.dumps({"reason": "a long neck", "rating": 4})
    if shown_names(request):  # Table I: the names shown, in alphabetical order
        return json.dumps({"ranking": sorted(shown_names(request), key=str.casefold)})
    return json.dumps({"description": "legs under a slab", "guesses": ["giraffe", "table"]})


# -- the recognition test (Table I) ----------------------------------------------------------
def shown_names(request: dict[str, Any]) -> list[str]:
    """The candidate names a recognition request lists (its first JSON list line)."""
    for message in request.get("messages", []):
        if message.get("role") != "user":
            continue
        for text in message_texts({"messages": [message]}):
            for line in text.splitlines():
                if line.startswith("["):
                    return list(json.loads(line))
    return []


def is_reask(request: dict[str, Any]) -> bool:
    """Whether the request re-asks after an invalid answer (it carries that answer)."""
    return any(m.get("role") == "assistant" for m in request.get("messages", []))


def alphabetical_ranker(
    invalid: Callable[[list[str]], bool] = lambda names: False,
) -> Callable[[dict[str, Any]], str]:
    """Ranking answers that are known in advance: the names shown, sorted case-insensitively.

    The first question (and its re-asks) whose names satisfy ``invalid`` gets an answer that
    leaves a name out every time, so that trial stays without a valid ranking.
    """
    state = {"invalid_open": True, "in_invalid": False}
    lock = threading.Lock()

    def reply(request: dict[str, Any]) -> str:
        names = shown_names(request)
        with lock:
            if not is_reask(request):
                state["in_invalid"] = state["invalid_open"] and invalid(names)
                if state["in_invalid"]:
                    state["invalid_open"] = False
            broken = state["in_invalid"]
        ranking = sorted(names, key=str.casefold)
        if broken:
            ranking = ranking[1:]
        return json.dumps({"ranking": ranking})

    return reply
