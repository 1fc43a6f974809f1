"""Usage accumulates call by call, and two snapshots subtract to a span."""

from __future__ import annotations

from idfra.llm.usage import Usage


def test_add_accumulates_every_field_in_place() -> None:
    total = Usage()
    total.add(Usage(calls=1, input_tokens=100, output_tokens=10, cost_usd=0.5, images_sent=2))
    total.add(Usage(calls=2, cache_hits=1, input_tokens=50, latency_s=1.5, unpriced_calls=1))
    assert total == Usage(
        calls=3,
        cache_hits=1,
        input_tokens=150,
        output_tokens=10,
        cost_usd=0.5,
        unpriced_calls=1,
        images_sent=2,
        latency_s=1.5,
    )


def test_plus_leaves_both_operands_alone() -> None:
    a, b = Usage(calls=1), Usage(calls=2)
    assert (a + b).calls == 3 and a.calls == 1 and b.calls == 2


def test_a_span_is_the_later_snapshot_minus_the_earlier() -> None:
    earlier = Usage(calls=2, input_tokens=40, cost_usd=0.25)
    later = Usage(calls=5, input_tokens=100, cost_usd=1.0)
    span = later - earlier
    assert (span.calls, span.input_tokens, span.cost_usd) == (3, 60, 0.75)
