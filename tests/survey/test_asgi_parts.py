"""The body cap and the security headers as ASGI middleware, driven directly (no server):
what each sends, byte for byte, for each kind of request."""

from __future__ import annotations

import asyncio
import base64
import hashlib
import json
from typing import Any

import pytest
from starlette.requests import ClientDisconnect

from idfra.survey.bodycap import BodyCap
from idfra.survey.headers import SecurityHeaders, content_security_policy, inline_hashes
from tests.survey.test_writer import run_async

CAP = 10


def drive(middleware_of, scope: dict, messages: list[dict], app) -> tuple[list[dict], list[dict]]:
    """Run the middleware around ``app`` once: (what it sent, what ``app`` received)."""
    sent: list[dict] = []
    received: list[dict] = []
    pending = list(messages)

    async def receive() -> dict:
        return pending.pop(0) if pending else {"type": "http.disconnect"}

    async def send(message: dict) -> None:
        sent.append(message)

    async def inner(scope: dict, receive_: Any, send_: Any) -> None:
        await app(scope, receive_, send_, received)

    async def main() -> None:
        await middleware_of(inner)(scope, receive, send)

    run_async(main)
    return sent, received


def capped(app):
    return BodyCap(app, max_bytes=CAP, timeout_s=5.0)


async def read_all_then_answer(scope, receive, send, received) -> None:
    while True:
        message = await receive()
        received.append(message)
        if not message.get("more_body"):
            break
    await send({"type": "http.response.start", "status": 204, "headers": []})
    await send({"type": "http.response.body", "body": b""})


def refusal(status: int, message: str) -> list[dict]:
    body = json.dumps({"error": message}).encode()
    return [
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"connection", b"close"),
            ],
        },
        {"type": "http.response.body", "body": body},
    ]


def http(*headers: tuple[bytes, bytes]) -> dict:
    return {"type": "http", "path": "/api/votes", "headers": list(headers)}


def test_a_body_of_the_cap_in_pieces_reaches_the_app():
    pieces = [
        {"type": "http.request", "body": b"12345", "more_body": True},
        {"type": "http.request", "body": b"67890", "more_body": False},
    ]
    sent, received = drive(capped, http((b"content-length", b"10")), pieces, read_all_then_answer)
    assert received == pieces
    assert [m.get("status") for m in sent] == [204, None]


def test_a_declared_length_past_the_cap_is_413_before_the_app_runs():
    sent, received = drive(capped, http((b"content-length", b"11")), [], read_all_then_answer)
    assert received == [] and sent == refusal(413, "the body is larger than 10 bytes")


@pytest.mark.parametrize("value", [b"12abc", b"-1", b""])
def test_a_length_that_is_no_number_is_400(value: bytes):
    sent, received = drive(capped, http((b"content-length", value)), [], read_all_then_answer)
    assert received == [] and sent == refusal(400, "Content-Length is not a number of bytes")


def test_a_length_with_spaces_is_read_and_other_headers_are_not_it():
    headers = [(b"x-content-length", b"nope"), (b"content-length", b" 3 ")]
    body = [{"type": "http.request", "body": b"abc", "more_body": False}]
    sent, received = drive(capped, http(*headers), body, read_all_then_answer)
    assert received == body and sent[0]["status"] == 204


def test_a_stream_past_the_cap_is_413_the_moment_it_passes():
    pieces = [
        {"type": "http.request", "body": b"123456", "more_body": True},
        {"type": "http.request", "body": b"78901", "more_body": True},
        {"type": "http.request", "body": b"never read", "more_body": False},
    ]
    sent, received = drive(capped, http(), pieces, read_all_then_answer)
    assert received == pieces[:1]
    assert sent == refusal(413, "the body is larger than 10 bytes")


def test_after_the_body_only_the_disconnect_is_passed_on():
    async def app(scope, receive, send, received) -> None:
        received.append(await receive())
        received.append(await receive())  # after the body: the client's disconnect
        await send({"type": "http.response.start", "status": 200, "headers": []})

    body = [{"type": "http.request", "body": b"{}"}]
    sent, received = drive(capped, http(), body, app)
    assert received == [*body, {"type": "http.disconnect"}]
    assert sent == [{"type": "http.response.start", "status": 200, "headers": []}]


def test_an_app_that_answered_before_the_body_passed_the_cap_gets_nothing_added():
    async def answers_first(scope, receive, send, received) -> None:
        await send({"type": "http.response.start", "status": 202, "headers": []})
        while (await receive()).get("more_body"):
            pass

    pieces = [{"type": "http.request", "body": b"x" * 11, "more_body": True}]
    sent, _ = drive(capped, http(), pieces, answers_first)
    assert sent == [{"type": "http.response.start", "status": 202, "headers": []}]


def test_a_client_that_left_is_answered_nothing():
    async def leaves(scope, receive, send, received) -> None:
        raise ClientDisconnect()

    sent, _ = drive(capped, http(), [], leaves)
    assert sent == []


def test_other_scopes_pass_both_middlewares_untouched():
    async def app(scope, receive, send, received) -> None:
        received.append(scope)
        received.append(await receive())
        await send({"type": "lifespan.startup.complete"})

    for middleware in (capped, lambda app: SecurityHeaders(app, csp="x")):
        scope = {"type": "lifespan", "headers": [(b"content-length", b"999")]}
        sent, received = drive(middleware, scope, [], app)
        assert received == [scope, {"type": "http.disconnect"}]
        assert sent == [{"type": "lifespan.startup.complete"}]


async def answer(scope, receive, send, received) -> None:
    received.append((scope["path"], await receive()))
    await send({"type": "http.response.start", "status": 200, "headers": [(b"x-app", b"1")]})
    await send({"type": "http.response.body", "body": b"ok"})


@pytest.mark.parametrize(
    ("path", "cached"),
    [("/api/next", False), ("/", True), ("/images/k.png", True), ("/apix", True)],
)
def test_every_answer_gets_the_headers_and_only_the_api_is_not_stored(path: str, cached: bool):
    scope = {"type": "http", "path": path, "headers": []}
    body = [{"type": "http.request", "body": b"{}"}]
    sent, received = drive(lambda app: SecurityHeaders(app, csp="default-src 'none'"), scope, body,
                           answer)  # fmt: skip
    assert received == [(path, body[0])]
    headers = dict(sent[0]["headers"])
    assert headers == {
        b"x-app": b"1",
        b"content-security-policy": b"default-src 'none'",
        b"x-frame-options": b"DENY",
        b"x-content-type-options": b"nosniff",
        b"referrer-policy": b"no-referrer",
        b"cross-origin-opener-policy": b"same-origin",
        **({} if cached else {b"cache-control": b"no-store"}),
    }
    assert sent[1] == {"type": "http.response.body", "body": b"ok"}


def sha(text: str) -> str:
    return f"'sha256-{base64.b64encode(hashlib.sha256(text.encode()).digest()).decode()}'"


def test_the_policy_names_each_inline_script_and_style_by_hash():
    page = (
        "<style>p{}</style><script>a()\n</script><div></div><script>b()</script><style>q{}</style>"
    )
    assert inline_hashes(page) == {
        "script": [sha("a()\n"), sha("b()")],
        "style": [sha("p{}"), sha("q{}")],
    }
    assert content_security_policy(page) == (
        f"default-src 'none'; script-src {sha('a()' + chr(10))} {sha('b()')}; "
        f"style-src {sha('p{}')} {sha('q{}')}; img-src 'self' data:; connect-src 'self'; "
        "base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    )
    assert content_security_policy("<p>nothing inline</p>") == (
        "default-src 'none'; script-src 'none'; style-src 'none'; img-src 'self' data:; "
        "connect-src 'self'; base-uri 'none'; form-action 'none'; frame-ancestors 'none'"
    )
    assert inline_hashes('<script src="x.js"></script>') == {"script": [], "style": []}


def test_after_the_body_the_disconnect_is_awaited_past_the_body_time_limit():
    sent: list[dict] = []
    received: list[dict] = []
    pending = [{"type": "http.request", "body": b"{}"}]

    async def receive() -> dict:
        await asyncio.sleep(0)  # a client's message takes a turn of the loop to arrive
        return pending.pop(0) if pending else {"type": "http.disconnect"}

    async def send(message: dict) -> None:
        sent.append(message)

    async def app(scope: dict, receive_: Any, send_: Any) -> None:
        received.append(await receive_())
        await asyncio.sleep(0.1)  # the body is in: its time limit no longer applies
        received.append(await receive_())
        await send_({"type": "http.response.start", "status": 200, "headers": []})

    async def main() -> None:
        await BodyCap(app, max_bytes=CAP, timeout_s=0.05)(http(), receive, send)

    run_async(main)
    assert received == [{"type": "http.request", "body": b"{}"}, {"type": "http.disconnect"}]
    assert sent == [{"type": "http.response.start", "status": 200, "headers": []}]
