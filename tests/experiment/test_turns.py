"""Tasks of one worker process take turns at its CPU, oldest first (idfra.experiment.turns)."""

from __future__ import annotations

import threading
import time
from contextlib import AbstractContextManager
from pathlib import Path

import pytest

from idfra.experiment.limiter import FileSlots, RequestLimiter
from idfra.experiment.turns import ComputeTurn, TaskTurn, TurnLimiter
from tests.fake_openai_server import FakeOpenAIServer, Text
from tests.small_set import small_set_replies

BOUND_S = 10.0  # every thread of these tests ends within this (a deadlock fails, never hangs)


def _busy(seconds: float) -> None:
    """Compute (hold the interpreter lock, as a robot build does) for ``seconds``."""
    end = time.perf_counter() + seconds
    while time.perf_counter() < end:
        sum(range(200))


def _join(threads: list[threading.Thread]) -> None:
    for thread in threads:
        thread.join(timeout=BOUND_S)
    assert not [t.name for t in threads if t.is_alive()]


def _dialogue(name: str, limiter: RequestLimiter, computed: list[tuple[str, float, float]]) -> None:
    """Three rounds of: compute 60 ms, then one request answered after 100 ms."""
    for _ in range(3):
        started = time.perf_counter()
        _busy(0.06)
        computed.append((name, started, time.perf_counter()))
        with limiter.slot():
            time.sleep(0.1)


def _two_tasks(tmp_path: Path, *, turns: bool) -> list[tuple[str, float, float]]:
    """Two tasks as threads of this process, started together; the older one has ticket 0."""
    slots = FileSlots(tmp_path / "slots", 4)
    turn = ComputeTurn()
    computed: list[tuple[str, float, float]] = []
    start = threading.Barrier(2)

    def task(name: str, ticket: int) -> None:
        start.wait(timeout=BOUND_S)
        if not turns:
            _dialogue(name, slots, computed)
            return
        mine = TaskTurn(turn, ticket)
        with mine.computing():
            _dialogue(name, TurnLimiter(slots, mine), computed)

    threads = [
        threading.Thread(target=task, args=("younger", 1)),
        threading.Thread(target=task, args=("older", 0)),
    ]
    for thread in threads:
        thread.start()
    _join(threads)
    return computed


def _overlaps(computed: list[tuple[str, float, float]]) -> int:
    """Pairs of compute spans of different tasks that overlap in time."""
    return sum(
        1
        for i, (a, a0, a1) in enumerate(computed)
        for b, b0, b1 in computed[i + 1 :]
        if a != b and a0 < b1 and b0 < a1
    )


def test_the_older_task_computes_first_and_no_two_tasks_compute_at_once(tmp_path: Path) -> None:
    computed = _two_tasks(tmp_path, turns=True)
    assert len(computed) == 6
    assert _overlaps(computed) == 0  # one task at the CPU at a time, each span whole
    first = min(computed, key=lambda c: c[1])
    assert first[0] == "older"
    # each compute of the younger task starts after the older one's compute of that round
    older = sorted(c[1] for c in computed if c[0] == "older")
    younger = sorted(c[1] for c in computed if c[0] == "younger")
    assert all(o < y for o, y in zip(older, younger, strict=True))


def test_without_turns_the_same_tasks_compute_interleaved(tmp_path: Path) -> None:
    """The measure of the test above sees interleaving where there is some (the GIL's
    round-robin): its zero overlaps are the turn's doing."""
    computed = _two_tasks(tmp_path, turns=False)
    assert len(computed) == 6
    assert _overlaps(computed) >= 1


def test_the_turn_goes_to_the_oldest_waiter_not_the_first_to_come() -> None:
    turn = ComputeTurn()
    order: list[int] = []
    assert turn.take(5)  # ticket 5 computes
    waiting = threading.Event()

    def wants(ticket: int) -> None:
        if turn.take(ticket):
            order.append(ticket)
            turn.give(ticket)

    threads = [threading.Thread(target=wants, args=(t,)) for t in (9, 7, 3)]
    for thread in threads:  # they come in the order 9, 7, 3
        thread.start()
        deadline = time.monotonic() + BOUND_S
        while thread.is_alive() and len(turn._waiting) < threads.index(thread) + 1:
            waiting.wait(0.005)
            assert time.monotonic() < deadline
    assert sorted(turn._waiting) == [3, 7, 9]
    turn.give(5)
    _join(threads)
    assert order == [3, 7, 9]
    assert turn.owner is None


def test_threads_of_one_task_share_its_turn_and_others_wait_for_all_of_them() -> None:
    """Blox-Net's candidates: three threads of task 0 hold the turn at once; task 1 has it
    only once the last of them gave it back."""
    turn = ComputeTurn()
    task = TaskTurn(turn, 0)
    inside = threading.Barrier(3)
    leave = threading.Event()
    events: list[str] = []

    def candidate(k: int) -> None:
        with task.computing():
            inside.wait(timeout=BOUND_S)  # all three hold it at once: no deadlock
            leave.wait(timeout=BOUND_S)
            time.sleep(0.02 * k)
            events.append(f"candidate {k} done")

    def other() -> None:
        with TaskTurn(turn, 1).computing():
            events.append("task 1 computes")

    candidates = [threading.Thread(target=candidate, args=(k,)) for k in range(3)]
    for thread in candidates:
        thread.start()
    deadline = time.monotonic() + BOUND_S
    while turn._holds < 3:
        time.sleep(0.005)
        assert time.monotonic() < deadline
    later = threading.Thread(target=other)
    later.start()
    time.sleep(0.05)
    assert events == []  # task 1 waits while task 0's candidates hold the turn
    leave.set()
    _join([*candidates, later])
    assert events == ["candidate 0 done", "candidate 1 done", "candidate 2 done",
                      "task 1 computes"]  # fmt: skip
    assert turn.owner is None


def test_a_thread_gives_the_turn_up_while_it_waits_for_its_request(tmp_path: Path) -> None:
    turn = ComputeTurn()
    older, younger = TaskTurn(turn, 0), TaskTurn(turn, 1)
    limiter = TurnLimiter(FileSlots(tmp_path / "slots", 1), older)
    seen: list[int | None] = []
    with older.computing():
        assert turn.owner == 0
        with limiter.slot():
            seen.append(turn.owner)  # free while the request is in flight
            with younger.computing():  # another task computes meanwhile
                seen.append(turn.owner)
        seen.append(turn.owner)  # taken back for the answer
    assert seen == [None, 1, 0]
    assert turn.owner is None


def test_a_waiter_computes_anyway_after_the_longest_wait() -> None:
    turn = ComputeTurn(wait_max_s=0.1)
    assert turn.take(0)
    started = time.monotonic()
    assert not turn.take(1)  # ticket 0 never gives it back
    assert 0.1 <= time.monotonic() - started < BOUND_S
    assert turn.owner == 0 and turn._waiting == []
    skipped = TaskTurn(turn, 2)
    with skipped.computing():  # computes without it, gives nothing back
        assert turn.owner == 0
    turn.give(0)
    assert turn.owner is None
    with pytest.raises(RuntimeError, match="task 3 gives back a turn held by None"):
        turn.give(3)


def test_a_task_that_computed_without_the_turn_asks_for_it_again_after_its_next_wait() -> None:
    turn = ComputeTurn(wait_max_s=0.1)
    assert turn.take(0)
    late = TaskTurn(turn, 1)
    with late.computing():
        assert turn.owner == 0  # not had within 0.1 s: computes without it
        turn.give(0)
        with late.waiting():  # an answer
            assert turn.owner is None
        assert turn.owner == 1  # back in the turns, not outside them for the rest of the task
    assert turn.owner is None


class _Recorded(TaskTurn):
    """A task's turn that names each thread that computes in it."""

    def __init__(self, turn: ComputeTurn, ticket: int) -> None:
        super().__init__(turn, ticket)
        self.threads: list[int] = []

    def computing(self) -> AbstractContextManager[None]:
        self.threads.append(threading.get_ident())
        return super().computing()


def test_a_bloxnet_task_frees_the_turn_while_all_its_candidates_wait(tmp_path: Path) -> None:
    """A real Blox-Net LLM task, two candidates at once, in its turn: when a request reaches
    the server, the turn is free or held by the task (its other candidate computing); with both
    candidates waiting it is free (the task's own thread, waiting for them, holds nothing)."""
    from idfra.experiment import parse_spec, plan_tasks
    from idfra.experiment.tasks import TaskSettings, execute_task
    from tests.experiment.test_processes import KEY, body

    turn = ComputeTurn()
    owners: list[int | None] = []

    def reply(request: dict[str, object]) -> Text:
        owners.append(turn.owner)
        return Text(small_set_replies(request), delay_s=0.2)

    with FakeOpenAIServer(default=reply) as server, pytest.MonkeyPatch.context() as env:
        for name, value in KEY.items():
            env.setenv(name, value)
        spec_body = body(tmp_path, agent="llm", methods=["bloxnet"], targets=1, runs=1,
                         url=server.url, max_requests=4)  # fmt: skip
        spec_body["bloxnet"] = {"candidates": 2, "corrections": 0}
        spec = parse_spec(spec_body)
        [task] = plan_tasks(spec)
        mine = _Recorded(turn, 0)
        limiter = TurnLimiter(FileSlots(tmp_path / "slots", 4), mine)
        with mine.computing():
            outcome = execute_task(task, TaskSettings.of(spec), tmp_path / "exp", limiter)
            assert turn.owner == 0  # taken back once the candidates are done
    assert outcome.status == "completed", outcome.error
    assert turn.owner is None
    assert len(owners) == len(server.requests) >= 4  # two designs and two ratings at least
    assert set(owners) <= {None, 0}
    assert owners.count(None) >= 2  # the second of each pair of candidates' requests
    # the task's thread, then each candidate's thread in its own, computes in the task's turn
    assert len(mine.threads) == 3 and len(set(mine.threads)) == 3
