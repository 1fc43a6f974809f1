"""A total deadline per HTTP request: connect, send and every read of the answer together.

A per-read timeout alone lets a server that sends one byte every so often keep a call
waiting forever. `DeadlineTransport` gives each request one deadline; every socket wait is
limited by what is left of it, and the answer's body is cut once it passes.
"""

from __future__ import annotations

import time
from collections.abc import Iterator
from typing import Any

import httpx2

TIMEOUT_KINDS = ("connect", "read", "write", "pool")


class _DeadlineTimeouts(dict[str, Any]):
    """The request's timeouts, each capped by the time left before the deadline.

    The HTTP layer looks a timeout up before each socket wait, so the cap shrinks as the
    request goes on.
    """

    def __init__(self, timeouts: dict[str, Any], deadline: float) -> None:
        super().__init__(timeouts)
        self._deadline = deadline

    def _capped(self, kind: str, default: Any) -> Any:
        own = super().get(kind, default)
        left = max(0.0, self._deadline - time.monotonic())
        return left if own is None else min(own, left)

    def get(self, key: str, default: Any = None) -> Any:
        return self._capped(key, default) if key in TIMEOUT_KINDS else super().get(key, default)

    def __getitem__(self, key: str) -> Any:
        return self._capped(key, None) if key in TIMEOUT_KINDS else super().__getitem__(key)


class _DeadlineStream(httpx2.SyncByteStream):
    def __init__(self, inner: Any, deadline: float, request: httpx2.Request) -> None:
        self._inner = inner
        self._deadline = deadline
        self._request = request

    def __iter__(self) -> Iterator[bytes]:
        for chunk in self._inner:
            if time.monotonic() > self._deadline:
                raise httpx2.ReadTimeout("the answer did not finish in time", request=self._request)
            yield chunk

    def close(self) -> None:
        close = getattr(self._inner, "close", None)
        if close is not None:
            close()


class DeadlineTransport(httpx2.BaseTransport):
    """An HTTP transport that gives every request at most `total_s` seconds in all.

    Args:
        total_s: The deadline of one request, from the first connect to the last byte.
        inner: The transport doing the work (a plain `httpx2.HTTPTransport` by default).
    """

    def __init__(self, total_s: float, inner: httpx2.BaseTransport | None = None) -> None:
        self.total_s = total_s
        self._inner = inner if inner is not None else httpx2.HTTPTransport()

    def handle_request(self, request: httpx2.Request) -> httpx2.Response:
        deadline = time.monotonic() + self.total_s
        timeouts = request.extensions.get("timeout") or {}
        request.extensions["timeout"] = _DeadlineTimeouts(dict(timeouts), deadline)
        response = self._inner.handle_request(request)
        response.stream = _DeadlineStream(response.stream, deadline, request)
        return response

    def close(self) -> None:
        self._inner.close()
