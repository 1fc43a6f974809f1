"""Request slots served in order of priority across threads and processes; a dead waiter's
place skipped; a waiter past its patience served anyway."""

from __future__ import annotations

import asyncio
import concurrent.futures
import multiprocessing
import os
import stat
import threading
import time
from pathlib import Path
from typing import Any

import pytest

import idfra.experiment.limiter as limiter
import idfra.experiment.slot_queue as slot_queue
from idfra.errors import LLMError
from idfra.experiment import FileSlots
from idfra.experiment.backends import RayBackend, Submission
from idfra.experiment.limiter import ActorSlots, SlotCounter
from idfra.experiment.slot_queue import QUEUE_DIR, QueuePlace, free_slots
from idfra.experiment.tasks import Task
from idfra.experiment.turns import ComputeTurn, TaskTurn, task_limiter


def _queued(directory: Path, count: int) -> None:
    """Wait (bounded) until ``count`` waiters have their place in the queue."""
    deadline = time.monotonic() + 10
    queue = directory / QUEUE_DIR
    while time.monotonic() < deadline:
        if queue.is_dir() and len([n for n in os.listdir(queue) if not n.startswith(".")]) >= count:
            return
        time.sleep(0.01)
    raise AssertionError(f"{count} waiters never queued in {queue}")


def _served(slots: FileSlots, priority: int, log: Path) -> None:
    # one holder at a time: the slot is the log's lock
    with slots.ranked(priority).slot(), log.open("a") as out:
        out.write(f"{priority}\n")


def test_waiters_of_threads_and_of_another_process_are_served_lowest_priority_first(
    tmp_path: Path,
):
    slots = FileSlots(tmp_path / "slots", 1)
    log = tmp_path / "served.txt"
    waiters: list[threading.Thread] = []
    child = None
    with slots.slot():  # held: everyone below queues
        for k, priority in enumerate([5, 1, 4]):
            waiters.append(threading.Thread(target=_served, args=(slots, priority, log)))
            waiters[-1].start()
            _queued(tmp_path / "slots", k + 1)
        child = multiprocessing.get_context("fork").Process(target=_served, args=(slots, 0, log))
        child.start()
        _queued(tmp_path / "slots", 4)
        waiters.append(threading.Thread(target=_served, args=(slots, 3, log)))
        waiters[-1].start()
        _queued(tmp_path / "slots", 5)
    for waiter in waiters:
        waiter.join(timeout=30)
    child.join(timeout=30)
    assert child.exitcode == 0
    assert log.read_text().split() == ["0", "1", "3", "4", "5"]
    assert os.listdir(tmp_path / "slots" / QUEUE_DIR) == []  # every place was left


def test_a_dead_waiters_place_is_skipped_and_removed_and_a_live_one_counted(tmp_path: Path):
    queue = tmp_path / QUEUE_DIR
    queue.mkdir()
    stale = queue / "000000000000-1-1-1"  # its waiter is gone: nobody holds its lock
    stale.write_text("")
    (queue / ".000000000000-2-2-2").write_text("")  # a place being made: not counted
    late = QueuePlace(tmp_path, 7)
    assert late.ahead(most=4) == 0
    assert not stale.exists()
    early = QueuePlace(tmp_path, 3)
    assert late.ahead(most=4) == 1 and early.ahead(most=4) == 0
    early.leave()
    early.leave()  # a second leave does nothing
    assert late.ahead(most=4) == 0
    late.leave()
    assert sorted(os.listdir(queue)) == [".000000000000-2-2-2"]


def test_the_waiters_ahead_are_counted_up_to_the_most_asked_for(tmp_path: Path):
    places = [QueuePlace(tmp_path, priority) for priority in range(5)]
    stale = tmp_path / QUEUE_DIR / "000000000003-1-1-1"  # among them, a dead waiter's
    stale.write_text("")
    last = QueuePlace(tmp_path, 9)
    assert [last.ahead(most=most) for most in (0, 2, 5, 6)] == [0, 2, 5, 5]
    assert not stale.exists()  # removed by the count that reached it
    for place in places:
        place.leave()
    assert last.ahead(most=2) == 0
    last.leave()


def test_a_waiter_defers_to_a_live_one_ahead_until_its_patience_runs_out(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    slots = FileSlots(tmp_path, 1, wait_max_s=0.3)
    ahead = QueuePlace(tmp_path, 0)  # waits, and never takes the free slot
    with (
        pytest.raises(LLMError, match=r"no model request slot free within 0\.3 s"),
        slots.ranked(2).slot(),
    ):
        pass
    with slots.slot():  # without a priority: no queue to wait in
        pass
    monkeypatch.setattr(slot_queue, "SLOT_PRIORITY_PATIENCE_S", 0.0)
    with slots.ranked(2).slot() as held:
        assert held.index == 0
    ahead.leave()


def test_two_free_slots_serve_the_first_two_waiters_at_once(tmp_path: Path):
    slots = FileSlots(tmp_path, 3, wait_max_s=0.3)
    first = QueuePlace(tmp_path, 0)
    # one of three held: two free, one live waiter ahead
    with slots.slot() as held, slots.ranked(1).slot() as second:
        assert second.index != held.index
        # now 1 ahead and 1 free: the next defers to the one ahead
        with pytest.raises(LLMError, match=r"within 0\.3 s"), slots.ranked(1).slot():
            pass
    first.leave()


def test_free_slots_counts_unheld_and_unmade_lock_files(tmp_path: Path):
    paths = [tmp_path / f"slot-{k}.lock" for k in range(3)]
    assert free_slots(paths) == 3
    slots = FileSlots(tmp_path, 3)
    with slots.slot(), slots.slot():
        assert free_slots(paths) == 1
    assert free_slots(paths) == 3


def test_a_negative_priority_is_refused(tmp_path: Path):
    with pytest.raises(ValueError, match="a number >= 0, got -1"):
        QueuePlace(tmp_path, -1)


def test_a_task_waits_for_lock_file_slots_at_its_ticket_and_for_others_as_they_are(
    tmp_path: Path,
):
    turn = TaskTurn(ComputeTurn(), 7)
    slots = FileSlots(tmp_path, 2)
    limiter = task_limiter(slots, turn)
    assert limiter.inner == FileSlots(tmp_path, 2, priority=7)
    assert limiter.turn is turn
    other = task_limiter(limiter, turn)  # any other limiter is kept as it is
    assert other.inner is limiter


def test_a_waiter_leaves_the_queue_once_it_holds_a_slot(tmp_path: Path):
    slots = FileSlots(tmp_path, 2, wait_max_s=0.3)
    with slots.ranked(0).slot() as first, slots.ranked(1).slot() as second:  # nobody ahead
        assert os.listdir(tmp_path / QUEUE_DIR) == []
        assert {first.index, second.index} == {0, 1}


def test_a_ray_backends_submissions_wait_for_lock_file_slots_in_their_order(tmp_path: Path):
    backend = object.__new__(RayBackend)  # no Ray started: only the limiter it hands out
    backend.limiter = FileSlots(tmp_path, 2)
    task = Task(method="idfra", target="tower", blocks="printed", run=0, seed=1)
    ranks = [backend._limiter_for(Submission(task, a), k) for k, a in enumerate((1, 1, 2))]
    assert [limiter.priority for limiter in ranks] == [0, 1, 2]
    assert {limiter.directory for limiter in ranks} == {tmp_path}
    actor = object()  # a cluster's slots: the attempt named too
    backend.limiter = ActorSlots(actor)
    named = backend._limiter_for(Submission(task, 2), 3)
    assert named == ActorSlots(actor, holder="idfra/tower/0#2", priority=3)


def _in_a_loop_of_its_own(scenario: Any) -> Any:
    # a thread of its own: an earlier test in this worker may leave an event loop running here
    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        return pool.submit(asyncio.run, scenario).result(timeout=30)


def test_the_cluster_counter_serves_ranked_calls_lowest_priority_first():
    counter = SlotCounter(1)
    served: list[int] = []

    async def ranked(priority: int) -> None:
        assert await counter.wait_acquire(10.0, f"task-{priority}", priority)
        served.append(priority)
        await asyncio.sleep(0.03)
        counter.release(f"task-{priority}")

    async def scenario() -> None:
        assert counter.acquire("first")
        calls = []
        for priority in (5, 1, 4, 3):
            calls.append(asyncio.ensure_future(ranked(priority)))
            await asyncio.sleep(0.03)  # in the queue before the next arrives
        assert sorted(counter.waiting) == [(1, 1), (3, 3), (4, 2), (5, 0)]
        counter.release("first")
        await asyncio.gather(*calls)

    _in_a_loop_of_its_own(scenario())
    assert served == [1, 3, 4, 5]
    assert counter.waiting == [] and counter.held == 0


def test_the_cluster_counter_leaves_free_slots_to_calls_ahead_until_its_patience_runs_out(
    monkeypatch: pytest.MonkeyPatch,
):
    counter = SlotCounter(2)

    async def scenario() -> tuple[bool, bool]:
        assert counter.acquire("a")  # one of two held
        counter.waiting.append((0, 99))  # a call ahead that has not taken the free slot yet
        deferred = await counter.wait_acquire(0.2, "b", 2)
        unranked = await counter.wait_acquire(0.2, "c")
        return deferred, unranked

    assert _in_a_loop_of_its_own(scenario()) == (False, True)
    counter.release("c")
    monkeypatch.setattr(limiter, "SLOT_PRIORITY_PATIENCE_S", 0.0)
    assert _in_a_loop_of_its_own(counter.wait_acquire(0.2, "b", 2))
    assert counter.waiting == [(0, 99)]  # only its own place was taken out


def test_a_waiter_a_slots_worth_back_sleeps_through_releases(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    slots = FileSlots(tmp_path, 1, wait_max_s=0.3)
    ahead = QueuePlace(tmp_path, 0)  # one live waiter ahead: as many as there are slots
    looks: list[int] = []
    counted = QueuePlace.ahead

    def ahead_of(place: QueuePlace, most: int) -> int:
        looks.append(most)
        return counted(place, most)

    monkeypatch.setattr(QueuePlace, "ahead", ahead_of)
    monkeypatch.setattr(limiter, "FILE_SLOT_POLL_FAR_S", 0.5)
    with pytest.raises(LLMError, match="no model request slot free"), slots.ranked(1).slot():
        pass
    assert looks == [1, 1]  # once, then once more after one long sleep: past the deadline
    ahead.leave()


def test_every_place_is_a_file_of_its_own_only_its_owner_may_open(tmp_path: Path):
    first, second = QueuePlace(tmp_path, 3), QueuePlace(tmp_path, 3)  # one thread, one priority
    names = sorted(os.listdir(tmp_path / QUEUE_DIR))
    assert len(names) == 2 and all(n.startswith("000000000003-") for n in names)
    assert second.ahead(most=4) + first.ahead(most=4) == 1  # one of them is ahead
    modes = {stat.S_IMODE((tmp_path / QUEUE_DIR / n).stat().st_mode) for n in names}
    assert modes == {0o600}
    (tmp_path / QUEUE_DIR / first.name).unlink()  # say the queue was cleared meanwhile
    first.leave()
    second.leave()
    assert os.listdir(tmp_path / QUEUE_DIR) == []


def test_a_ray_task_runners_tasks_compute_in_turns_and_wait_at_their_ticket(
    tmp_path: Path, monkeypatch: pytest.MonkeyPatch
):
    import idfra.experiment.backends as backends

    runner = backends.TaskRunner()  # the actor's class itself: no Ray needed to call it
    seen: list[tuple[Any, int | None]] = []

    def ray_task(task: Task, settings: Any, root: str, limiter: Any) -> str:
        seen.append((limiter, runner._turn.owner))
        return f"ran {task.key}"

    monkeypatch.setattr(backends, "_ray_task", ray_task)
    task = Task(method="idfra", target="tower", blocks="printed", run=0, seed=1)
    slots = FileSlots(tmp_path, 2, priority=4)
    assert runner.run(task, None, str(tmp_path), slots, 4) == "ran idfra/tower/0"
    ((limiter, owner),) = seen
    assert owner == 4  # computing in its turn
    assert limiter.turn.ticket == 4 and limiter.inner == slots
    assert runner._turn.owner is None  # given back at the end


def test_slot_files_are_owner_only_and_a_count_below_one_is_refused(tmp_path: Path):
    with FileSlots(tmp_path, 1).slot():
        assert stat.S_IMODE((tmp_path / "slot-0.lock").stat().st_mode) == 0o600
    with pytest.raises(ValueError, match=r"^FileSlots needs count >= 1, got 0$"):
        FileSlots(tmp_path, 0)


def test_the_cluster_counter_counts_each_holders_slots_and_forgets_an_unknown_one():
    counter = SlotCounter(3)
    assert counter.peak() == 0
    assert counter.acquire("a") and counter.acquire("a") and counter.acquire("b")
    assert counter.holders == {"a": 2, "b": 1} and counter.peak() == 3
    counter.release_holder("ghost")  # never held a slot: nothing to give back
    assert counter.held == 3 and "ghost" in counter.dead
    counter.release_holder("a")
    assert counter.held == 1 and counter.holders == {"b": 1}
