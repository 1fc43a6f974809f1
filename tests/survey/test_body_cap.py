"""Request bodies are capped while they stream in: 413 at once for a declared length or a
stream past the cap, 408 for a body that trickles, and flat memory under large uploads."""

from __future__ import annotations

import asyncio
import json
import socket
import time
from pathlib import Path

import pytest

from idfra.config import SURVEY_MAX_BODY_BYTES
from idfra.survey.bodycap import BodyCap
from tests.survey.helpers import Client, ServerProcess
from tests.survey.test_writer import run_async
from tests.survey.uploads import concurrent_uploads, peak_rss_mib

UPLOAD_BYTES = 100 * 1024 * 1024
UPLOADS = 6
FLAT_MIB = 20.0  # what the server may grow by while refusing them (it grew ~125 MiB per upload)
ANSWER_TIMEOUT_S = 5.0


def exchange(port: int, request: bytes) -> tuple[bytes, bool]:
    """Send ``request`` and read until the server closes: (what came back, whether it closed
    within the timeout)."""
    with socket.create_connection(("127.0.0.1", port), timeout=ANSWER_TIMEOUT_S) as sock:
        sock.sendall(request)
        reply = b""
        try:
            while got := sock.recv(65536):
                reply += got
        except TimeoutError:
            return reply, False
    return reply, True


def head(port: int, framing: str, path: str = "/api/votes") -> bytes:
    return (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
        f"Content-Type: application/json\r\n{framing}\r\n\r\n"
    ).encode()


@pytest.mark.parametrize("path", ["/api/votes", "/api/participants", "/api/next"])
def test_a_declared_length_over_the_cap_is_413_before_any_body_is_sent(server, path: str):
    started = time.monotonic()
    reply, closed = exchange(server.port, head(server.port, "Content-Length: 200000000", path))
    assert reply.startswith(b"HTTP/1.1 413 ")
    assert b"connection: close" in reply.lower()
    assert json.loads(reply.split(b"\r\n\r\n", 1)[1]) == {
        "error": f"the body is larger than {SURVEY_MAX_BODY_BYTES} bytes"
    }
    assert closed and time.monotonic() - started < ANSWER_TIMEOUT_S


def test_a_chunked_stream_past_the_cap_is_413_without_waiting_for_its_end(server):
    piece = b"[" * (SURVEY_MAX_BODY_BYTES + 1)
    chunk = f"{len(piece):x}\r\n".encode() + piece + b"\r\n"  # and no final chunk: still open
    reply, closed = exchange(server.port, head(server.port, "Transfer-Encoding: chunked") + chunk)
    assert reply.startswith(b"HTTP/1.1 413 ") and closed


def test_a_body_of_exactly_the_cap_is_read_and_judged(server):
    body = json.dumps({"participant": "P", "pair": "giraffe-0", "choice": "left"})
    body += " " * (SURVEY_MAX_BODY_BYTES - len(body))
    answer = Client(server.port).request("POST", "/api/votes", body.encode())
    assert answer.status == 404  # read whole: an unknown participant, not a body too large
    chunked = head(server.port, "Transfer-Encoding: chunked") + (
        f"{len(body):x}\r\n{body}\r\n0\r\n\r\n".encode()
    )
    with socket.create_connection(("127.0.0.1", server.port), timeout=ANSWER_TIMEOUT_S) as sock:
        sock.sendall(chunked)
        assert sock.recv(65536).startswith(b"HTTP/1.1 404 ")


def test_a_body_that_trickles_past_its_time_is_408():
    sent: list[dict] = []

    async def app(scope, receive, send) -> None:
        while (await receive()).get("more_body"):
            pass
        raise AssertionError("the body never ends")

    async def receive() -> dict:
        await asyncio.sleep(0.02)
        return {"type": "http.request", "body": b"[", "more_body": True}

    async def send(message: dict) -> None:
        sent.append(message)

    async def main() -> None:
        cap = BodyCap(app, max_bytes=SURVEY_MAX_BODY_BYTES, timeout_s=0.2)
        await cap({"type": "http", "headers": []}, receive, send)

    started = time.monotonic()
    run_async(main)
    assert 0.2 <= time.monotonic() - started < 2.0
    assert sent[0]["status"] == 408
    assert json.loads(sent[1]["body"]) == {"error": "the body took longer than 0.2 s"}


def test_a_content_length_that_is_no_number_is_400(server):
    reply, _ = exchange(server.port, head(server.port, "Content-Length: 12abc"))
    assert reply.startswith(b"HTTP/1.1 400 ")


@pytest.mark.slow
def test_memory_stays_flat_under_concurrent_100_mb_uploads(pairs_file: Path, tmp_path: Path):
    server = ServerProcess(pairs_file, tmp_path / "votes.sqlite")
    try:
        client = Client(server.port)
        participant = client.join()  # warm: the app has answered once
        client.close()
        before = peak_rss_mib(server.proc.pid)
        uploads = concurrent_uploads(server.port, "/api/votes", UPLOAD_BYTES, UPLOADS)
        after = peak_rss_mib(server.proc.pid)
        client = Client(server.port)
        assert client.next(participant).status == 200  # and it still serves
        client.close()
    finally:
        log = server.kill()
    print(f"peak RSS {before:.1f} MiB before, {after:.1f} MiB after {UPLOADS} uploads")
    assert after - before < FLAT_MIB
    assert all(u.sent < UPLOAD_BYTES for u in uploads)  # every one was cut short
    assert {u.status for u in uploads} <= {413, None}  # None: reset while still sending
    assert any(u.status == 413 for u in uploads)
    assert "Traceback" not in log
