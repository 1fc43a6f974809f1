"""A cap on request bodies, applied while they stream in.

A declared ``Content-Length`` above the cap is answered 413 before a byte of the body is
read; a chunked body is counted as it arrives and answered 413 the moment it passes the cap.
Either way the connection is closed, so the rest of the body is never read, and a body that
trickles in for longer than its time limit is answered 408. The app behind sees at most the
cap in memory per request, whatever the client sends.
"""

from __future__ import annotations

import asyncio
import json
import time

from starlette.requests import ClientDisconnect
from starlette.types import ASGIApp, Message, Receive, Scope, Send


class _Refused(Exception):
    def __init__(self, status: int, message: str) -> None:
        super().__init__(message)
        self.status = status
        self.message = message


async def _refuse(send: Send, status: int, message: str) -> None:
    body = json.dumps({"error": message}).encode()
    await send(
        {
            "type": "http.response.start",
            "status": status,
            "headers": [
                (b"content-type", b"application/json"),
                (b"content-length", str(len(body)).encode()),
                (b"connection", b"close"),  # the unread rest of the body is never read
            ],
        }
    )
    await send({"type": "http.response.body", "body": body})


def _declared_length(scope: Scope) -> int | None:
    for name, value in scope.get("headers", []):
        if name == b"content-length":
            text = value.decode("latin-1").strip()
            if not text.isdigit():
                raise _Refused(400, "Content-Length is not a number of bytes")
            return int(text)
    return None


class BodyCap:
    """ASGI middleware: at most ``max_bytes`` of body per request, within ``timeout_s``."""

    def __init__(self, app: ASGIApp, *, max_bytes: int, timeout_s: float) -> None:
        self.app = app
        self.max_bytes = max_bytes
        self.timeout_s = timeout_s

    async def __call__(self, scope: Scope, receive: Receive, send: Send) -> None:
        if scope["type"] != "http":
            await self.app(scope, receive, send)
            return
        too_large = f"the body is larger than {self.max_bytes} bytes"
        try:
            declared = _declared_length(scope)
        except _Refused as refused:
            await _refuse(send, refused.status, refused.message)
            return
        if declared is not None and declared > self.max_bytes:
            await _refuse(send, 413, too_large)
            return
        received = 0
        body_done = False
        deadline = time.monotonic() + self.timeout_s
        started = False

        async def capped_receive() -> Message:
            nonlocal received, body_done
            if body_done:
                return await receive()  # after the body: only the disconnect is left to hear
            try:
                message = await asyncio.wait_for(receive(), max(0.0, deadline - time.monotonic()))
            except TimeoutError:
                raise _Refused(408, f"the body took longer than {self.timeout_s:g} s") from None
            if message["type"] == "http.request":
                received += len(message.get("body", b""))
                if received > self.max_bytes:
                    raise _Refused(413, too_large)
                body_done = not message.get("more_body", False)
            return message

        async def watched_send(message: Message) -> None:
            nonlocal started
            if message["type"] == "http.response.start":
                started = True
            await send(message)

        try:
            await self.app(scope, capped_receive, watched_send)
        except ClientDisconnect:
            return  # the client left before its body was in: nobody to answer
        except _Refused as refused:
            if started:  # the app answered before reading all of its body: nothing to add
                return
            await _refuse(send, refused.status, refused.message)
