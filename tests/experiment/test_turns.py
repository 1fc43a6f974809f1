"""Tasks of one worker process take turns at its CPU: a task that has its answer computes alone
until its next request; the turns go in the order asked; threads that did not join, failed
requests and long waits take none. Their requests wait for slots oldest task first."""

from __future__ import annotations

import threading
import time
from collections.abc import Callable
from pathlib import Path

import pytest

from idfra.experiment.limiter import FileSlots
from idfra.experiment.turns import CpuTurn, SlotLine, TurnTakingSlots

WAIT_S = 10.0  # every wait of these tests is bounded


def start(body: Callable[[], None]) -> threading.Thread:
    thread = threading.Thread(target=body, daemon=True)
    thread.start()
    return thread


def test_a_task_with_its_answer_computes_alone_until_its_next_request(tmp_path: Path):
    turn = CpuTurn()
    slots = TurnTakingSlots(FileSlots(tmp_path, 2), turn, SlotLine(), age=0)
    a_computes, a_may_ask, b_computes = threading.Event(), threading.Event(), threading.Event()
    seen: dict[str, bool] = {}

    def task_a() -> None:
        with turn.joined():
            with slots.slot():
                pass  # the first answer
            seen["a holds after its answer"] = turn.holds()
            a_computes.set()
            a_may_ask.wait(WAIT_S)
            with slots.slot():
                seen["a holds while asking"] = turn.holds()
                b_computes.wait(WAIT_S)  # b computes while a's request is in flight

    def task_b() -> None:
        a_computes.wait(WAIT_S)
        with turn.joined():
            with slots.slot():
                pass
            seen["b holds after its answer"] = turn.holds()
            b_computes.set()

    threads = [start(task_a), start(task_b)]
    assert a_computes.wait(WAIT_S)
    assert not b_computes.wait(0.3)  # b has its answer but waits for a's turn to end
    a_may_ask.set()
    assert b_computes.wait(WAIT_S)
    for thread in threads:
        thread.join(WAIT_S)
    assert seen == {
        "a holds after its answer": True,
        "a holds while asking": False,
        "b holds after its answer": True,
    }
    assert not turn.holds() and turn.take(0.0)  # the last task's turn ended with it


def wait_in_line(turn: CpuTurn, count: int) -> None:
    deadline = time.monotonic() + WAIT_S
    while turn.waiting() != count:
        assert time.monotonic() < deadline, f"{turn.waiting()} in line, not {count}"
        time.sleep(0.005)


def test_turns_are_given_in_the_order_they_were_asked_for():
    turn = CpuTurn()
    assert turn.take()
    order: list[int] = []

    def asker(k: int) -> Callable[[], None]:
        def body() -> None:
            assert turn.take(WAIT_S)
            order.append(k)
            turn.give_back()

        return body

    threads = []
    for k in range(3):
        threads.append(start(asker(k)))
        wait_in_line(turn, k + 1)
    turn.give_back()
    for thread in threads:
        thread.join(WAIT_S)
    assert order == [0, 1, 2]


def test_a_thread_that_did_not_join_and_a_failed_request_take_no_turn(tmp_path: Path):
    turn = CpuTurn()
    slots = TurnTakingSlots(FileSlots(tmp_path, 1), turn, SlotLine(), age=0)
    assert turn.take()  # another task computes
    with slots.slot():  # a thread of no task (a Blox-Net candidate's) is not held back
        pass
    assert turn.holds()  # and the turn it did not join stays with its holder
    turn.give_back()
    seen: list[bool] = []

    def task() -> None:
        with turn.joined():
            with pytest.raises(RuntimeError), slots.slot():
                raise RuntimeError("HTTP 429")  # the retry waits its backoff without a turn
            seen.append(turn.holds())
            with slots.slot():
                pass
            seen.append(turn.holds())
        seen.append(turn.holds())

    thread = start(task)
    thread.join(WAIT_S)
    assert seen == [False, True, False]


def test_a_thread_that_waits_too_long_for_its_turn_goes_on_without_it():
    turn = CpuTurn()
    assert turn.take()
    result: list[bool] = []
    thread = start(lambda: result.append(turn.take(0.05)))
    thread.join(WAIT_S)
    assert result == [False]
    assert turn.waiting() == 0
    follower = start(lambda: result.append(turn.take(WAIT_S)))
    turn.give_back()  # the one that gave up is out of the line: the next gets the turn
    follower.join(WAIT_S)
    assert result == [False, True]


def test_requests_wait_for_their_slots_oldest_task_first(tmp_path: Path):
    line = SlotLine()
    limiter = FileSlots(tmp_path, 1)
    order: list[int] = []

    def task_slots(age: int) -> TurnTakingSlots:
        return TurnTakingSlots(limiter, CpuTurn(), line, age=age)

    def ask(age: int) -> Callable[[], None]:
        def body() -> None:
            with task_slots(age).slot():
                order.append(age)

        return body

    with task_slots(5).slot():  # a request in flight holds the only slot
        threads = []
        for age, ahead in ((9, 0), (1, 1), (4, 2)):  # arriving: young, oldest, middle
            threads.append(start(ask(age)))
            deadline = time.monotonic() + WAIT_S
            while line.waiting() != ahead:  # wait until it stands in line
                assert time.monotonic() < deadline, f"{line.waiting()} in line, not {ahead}"
                time.sleep(0.005)
    for thread in threads:
        thread.join(WAIT_S)
    assert order == [9, 1, 4]  # the first to arrive was at the limiter already; then by age


def test_a_request_that_waits_too_long_in_line_goes_to_the_limiter_anyway():
    line = SlotLine()
    with line.first(0):
        started = time.monotonic()
        with line.first(1, wait_max_s=0.05):
            assert time.monotonic() - started < WAIT_S
    assert line.waiting() == 0
