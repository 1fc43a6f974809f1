"""How long to wait before trying a request again: exponential backoff with jitter, and the
server's own `Retry-After` where it gives one (bounded)."""

from __future__ import annotations

import random
import threading
from collections.abc import Mapping
from datetime import UTC, datetime
from email.utils import parsedate_to_datetime
from typing import Protocol, runtime_checkable

RETRY_AFTER_STATUSES = frozenset({429, 503})


@runtime_checkable
class SharedPause(Protocol):
    """A held request slot that can hold back every sharer's next request (a server's
    Retry-After applies to all its clients, not only to the one it answered)."""

    def pause(self, seconds: float) -> None: ...


class Backoff:
    """Waits between retries; safe to share between threads.

    Args:
        base_s: The first wait; doubles per retry, times a jitter in [0.5, 1].
        max_s: The longest backoff.
        retry_after_max_s: The longest `Retry-After` honoured.
        seed: Seeds the jitter.
    """

    def __init__(self, base_s: float, max_s: float, retry_after_max_s: float, seed: int) -> None:
        self.base_s = base_s
        self.max_s = max_s
        self.retry_after_max_s = retry_after_max_s
        self._rng = random.Random(seed)
        self._lock = threading.Lock()

    def delay(
        self, retry: int, status: int | None = None, headers: Mapping[str, str] | None = None
    ) -> float:
        """The wait before retry number ``retry + 1`` after an answer of ``status``."""
        if status in RETRY_AFTER_STATUSES and headers is not None:
            wait = retry_after_seconds(headers)
            if wait is not None:
                return min(wait, self.retry_after_max_s)
        with self._lock:
            jitter = self._rng.uniform(0.5, 1.0)
        return float(min(self.max_s, self.base_s * 2**retry) * jitter)


def retryable(status: int) -> bool:
    return status in (408, 409, 429) or status >= 500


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
