"""Waits between retries: doubling backoff with jitter, a server's Retry-After, both bounded."""

from __future__ import annotations

from idfra.llm.retry import Backoff, retryable


def test_backoff_doubles_with_jitter_up_to_its_cap():
    backoff = Backoff(base_s=1.0, max_s=5.0, retry_after_max_s=60.0, seed=0)
    waits = [backoff.delay(retry) for retry in range(6)]
    for retry, wait in enumerate(waits):
        cap = min(5.0, 2.0**retry)
        assert 0.5 * cap <= wait <= cap


def test_retry_after_is_honoured_for_429_and_503_only_and_capped():
    backoff = Backoff(base_s=1.0, max_s=5.0, retry_after_max_s=20.0, seed=0)
    assert backoff.delay(0, 429, {"retry-after": "7"}) == 7.0
    assert backoff.delay(0, 503, {"retry-after": "700"}) == 20.0
    assert backoff.delay(0, 500, {"retry-after": "7"}) <= 1.0


def test_which_statuses_are_retried():
    assert [s for s in (400, 401, 404, 408, 409, 422, 429, 500, 503) if retryable(s)] == [
        408,
        409,
        429,
        500,
        503,
    ]
