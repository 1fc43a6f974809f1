"""Independent asks at once: answers in order, the caller waiting out of its turn, errors kept."""

from __future__ import annotations

import threading
from collections.abc import Iterator
from contextlib import contextmanager

import pytest

from idfra.agents.llm.side_by_side import ONE_AT_A_TIME, SideBySide


def test_one_at_a_time_runs_every_call_in_the_callers_thread_in_order():
    seen: list[tuple[int, int]] = []
    out = ONE_AT_A_TIME.map(lambda k: seen.append((k, threading.get_ident())) or 10 * k, [3, 1, 2])
    assert out == [30, 10, 20]
    assert seen == [
        (3, threading.get_ident()),
        (1, threading.get_ident()),
        (2, threading.get_ident()),
    ]


def test_asks_at_once_run_together_and_come_back_in_the_items_order():
    together = threading.Barrier(3, timeout=10)  # broken unless all three wait at once
    names: set[str] = set()

    def ask(k: int) -> int:
        together.wait()
        names.add(threading.current_thread().name)
        return k * k

    assert SideBySide(3).map(ask, [4, 2, 3]) == [16, 4, 9]
    assert names == {"ask_0", "ask_1", "ask_2"}  # named so in tracebacks and profiles


def test_no_more_than_asks_calls_run_at_once():
    lock = threading.Lock()
    running = [0, 0]  # now, most

    def ask(k: int) -> int:
        with lock:
            running[0] += 1
            running[1] = max(running[1], running[0])
        threading.Event().wait(0.05)
        with lock:
            running[0] -= 1
        return k

    assert SideBySide(2).map(ask, list(range(6))) == list(range(6))
    assert running[1] == 2


def test_the_caller_waits_inside_waiting_only_when_calls_go_to_threads():
    entered: list[str] = []

    @contextmanager
    def waiting() -> Iterator[None]:
        entered.append("in")
        yield
        entered.append("out")

    asks = SideBySide(4, waiting=waiting)
    assert asks.map(lambda k: k, [7]) == [7]  # a single call: in the caller's thread
    assert entered == []
    assert asks.map(lambda k: k + 1, [1, 2]) == [2, 3]
    assert entered == ["in", "out"]
    assert SideBySide(1, waiting=waiting).map(lambda k: k, [1, 2]) == [1, 2]
    assert entered == ["in", "out"]


def test_the_first_items_error_is_raised_after_every_call_has_ended():
    ended: list[int] = []

    def ask(k: int) -> int:
        if k == 1:
            threading.Event().wait(0.1)
            ended.append(k)
            raise ValueError("item 1")
        if k == 2:
            raise KeyError("item 2")
        threading.Event().wait(0.2)
        ended.append(k)
        return k

    with pytest.raises(ValueError, match="item 1"):
        SideBySide(3).map(ask, [0, 1, 2])
    assert sorted(ended) == [0, 1]


def test_asks_below_one_are_refused():
    with pytest.raises(ValueError, match="asks >= 1, got 0"):
        SideBySide(0)
