"""Large request bodies streamed at the survey, and the server's peak memory while it takes them."""

from __future__ import annotations

import socket
import threading
from dataclasses import dataclass, field
from pathlib import Path

CHUNK_BYTES = 1 << 20
UPLOAD_TIMEOUT_S = 60.0


def peak_rss_mib(pid: int) -> float:
    """The process's peak resident set (VmHWM) in MiB."""
    for line in Path(f"/proc/{pid}/status").read_text().splitlines():
        if line.startswith("VmHWM:"):
            return int(line.split()[1]) / 1024
    raise AssertionError(f"/proc/{pid}/status has no VmHWM")


@dataclass
class Upload:
    """What one streamed upload saw: the status line (or none) and the bytes it got out."""

    status: int | None = None
    sent: int = 0
    errors: list[str] = field(default_factory=list)


def stream_upload(port: int, path: str, total: int, *, chunked: bool) -> Upload:
    """POST ``total`` bytes of JSON-looking filler, declared by Content-Length or chunked,
    stopping when the server answers or closes."""
    upload = Upload()
    framing = "Transfer-Encoding: chunked" if chunked else f"Content-Length: {total}"
    head = (
        f"POST {path} HTTP/1.1\r\nHost: 127.0.0.1:{port}\r\n"
        f"Content-Type: application/json\r\n{framing}\r\n\r\n"
    ).encode()
    chunk = b"[" * CHUNK_BYTES
    with socket.create_connection(("127.0.0.1", port), timeout=UPLOAD_TIMEOUT_S) as sock:
        sock.sendall(head)
        reply = bytearray()
        sock.setblocking(True)
        try:
            while upload.sent < total:
                piece = chunk[: min(CHUNK_BYTES, total - upload.sent)]
                data = f"{len(piece):x}\r\n".encode() + piece + b"\r\n" if chunked else piece
                sock.sendall(data)
                upload.sent += len(piece)
                sock.setblocking(False)
                try:
                    got = sock.recv(65536)
                    if got:
                        reply += got
                        break  # the server has answered: stop sending
                    break  # closed
                except BlockingIOError:
                    pass
                finally:
                    sock.setblocking(True)
            if chunked and upload.sent >= total:
                sock.sendall(b"0\r\n\r\n")
        except OSError as exc:
            upload.errors.append(repr(exc))
        try:
            sock.settimeout(UPLOAD_TIMEOUT_S)
            while b"\r\n" not in reply:
                got = sock.recv(65536)
                if not got:
                    break
                reply += got
        except OSError as exc:
            upload.errors.append(repr(exc))
    if reply.startswith(b"HTTP/1.1 "):
        upload.status = int(reply[9:12])
    return upload


def concurrent_uploads(port: int, path: str, total: int, count: int) -> list[Upload]:
    """``count`` uploads at once, half by Content-Length and half chunked."""
    results: list[Upload] = [Upload() for _ in range(count)]

    def one(n: int) -> None:
        try:
            results[n] = stream_upload(port, path, total, chunked=n % 2 == 1)
        except OSError as exc:
            results[n].errors.append(repr(exc))

    threads = [threading.Thread(target=one, args=(n,)) for n in range(count)]
    for thread in threads:
        thread.start()
    for thread in threads:
        thread.join(timeout=2 * UPLOAD_TIMEOUT_S)
    return results
