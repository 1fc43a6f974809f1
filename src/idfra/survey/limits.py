"""Rate limits per client address: a token bucket for each, refilled at a steady rate.

A client may spend its whole bucket at once (a burst of ``per_minute`` requests) and then
one request per ``60 / per_minute`` seconds. The buckets live in memory, in least-recently
used order, at most ``max_clients`` of them: a flood of new addresses forgets the idlest.
"""

from __future__ import annotations

import ipaddress
import math
import time
from collections import OrderedDict
from collections.abc import Callable

from starlette.types import Scope

from idfra.config import SURVEY_IPV6_PREFIX, SURVEY_RATE_TRACKED_CLIENTS

UNKNOWN_CLIENT = "unknown"


class RateLimiter:
    def __init__(
        self,
        per_minute: int,
        *,
        max_clients: int = SURVEY_RATE_TRACKED_CLIENTS,
        clock: Callable[[], float] = time.monotonic,
    ) -> None:
        if per_minute < 1:
            raise ValueError(f"a rate limit must allow at least 1 a minute, got {per_minute}")
        self.capacity = float(per_minute)
        self.per_second = per_minute / 60.0
        self.max_clients = max_clients
        self.clock = clock
        self._buckets: OrderedDict[str, tuple[float, float]] = OrderedDict()  # tokens, when

    def take(self, client: str) -> float:
        """Spend one request of ``client``'s budget: 0 when allowed, else the seconds until
        one is allowed again (nothing is spent then)."""
        now = self.clock()
        tokens, then = self._buckets.pop(client, (self.capacity, now))
        tokens = min(self.capacity, tokens + (now - then) * self.per_second)
        if tokens >= 1.0:
            self._buckets[client] = (tokens - 1.0, now)
            wait = 0.0
        else:
            self._buckets[client] = (tokens, now)
            wait = (1.0 - tokens) / self.per_second
        while len(self._buckets) > self.max_clients:
            self._buckets.popitem(last=False)
        return wait

    def __len__(self) -> int:
        return len(self._buckets)


def retry_after(wait_s: float) -> str:
    """The Retry-After header for a wait: whole seconds, rounded up, at least 1."""
    return str(max(1, math.ceil(wait_s)))


def _forwarded_for(scope: Scope) -> str | None:
    values = [v.decode("latin-1") for k, v in scope.get("headers", []) if k == b"x-forwarded-for"]
    if not values:
        return None
    # the proxy in front appends the address it saw: the last entry is the one to trust
    last = ",".join(values).split(",")[-1].strip()
    return last or None


def client_address(scope: Scope, *, proxy_headers: bool) -> str:
    """The address a request is limited by: the peer, or with ``proxy_headers`` the address
    the reverse proxy saw (X-Forwarded-For); an IPv6 address counts as its whole /64."""
    address = _forwarded_for(scope) if proxy_headers else None
    if address is None:
        client = scope.get("client")
        address = client[0] if client else UNKNOWN_CLIENT
    try:
        parsed = ipaddress.ip_address(address)
    except ValueError:
        return address[:64]  # not an IP (a unix socket, a proxy's odd value): as it is
    if isinstance(parsed, ipaddress.IPv6Address):
        if parsed.ipv4_mapped is not None:
            return str(parsed.ipv4_mapped)
        return str(ipaddress.IPv6Network((parsed, SURVEY_IPV6_PREFIX), strict=False))
    return str(parsed)
