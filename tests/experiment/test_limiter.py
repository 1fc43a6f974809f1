"""Model requests in flight stay within the limit across clients (lock files, or a counter
for a cluster)."""

from __future__ import annotations

import concurrent.futures
import threading
import time
from pathlib import Path

from idfra.experiment import FileSlots
from idfra.llm import LLMClient
from tests.fake_openai_server import FakeOpenAIServer, Text


def test_request_slots_hold_requests_in_flight_to_the_limit_across_clients(tmp_path: Path):
    slots = FileSlots(tmp_path / "slots", 2)
    with FakeOpenAIServer(default=Text("hello", delay_s=0.15)) as server:
        clients = [
            LLMClient(base_url=server.url, model="m", request_slot=slots.slot) for _ in range(5)
        ]
        threads = [
            threading.Thread(target=c.ask_text, args=([{"role": "user", "content": "hi"}],),
                             kwargs={"stage": "t", "temperature": 0.0})
            for c in clients
        ]  # fmt: skip
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(timeout=30)
        assert len(server.requests) == 5
        assert server.max_in_flight == 2
    with FakeOpenAIServer(default=Text("hello", delay_s=0.15)) as server:
        free = [LLMClient(base_url=server.url, model="m") for _ in range(3)]
        threads = [
            threading.Thread(target=c.ask_text, args=([{"role": "user", "content": "hi"}],),
                             kwargs={"stage": "t", "temperature": 0.0})
            for c in free
        ]  # fmt: skip
        for thread in threads:
            thread.start()
        for thread in threads:
            thread.join(timeout=30)
        assert server.max_in_flight == 3  # without slots nothing holds them back


def test_the_cluster_slot_counter_hands_out_at_most_its_count():
    from idfra.experiment.limiter import SlotCounter

    counter = SlotCounter(2)
    assert [counter.acquire() for _ in range(3)] == [True, True, False]
    counter.release()
    assert counter.acquire() and not counter.acquire()
    assert counter.peak() == 2


def test_a_429_with_retry_after_pauses_every_client_sharing_the_slots(tmp_path: Path):
    from tests.fake_openai_server import Status

    slots = FileSlots(tmp_path / "slots", 4)
    pause_s = 0.8
    with FakeOpenAIServer(
        [Status(429, headers={"Retry-After": str(pause_s)})], default=Text("ok", delay_s=0.05)
    ) as server:
        first = LLMClient(base_url=server.url, model="m", request_slot=slots.slot, max_retries=3)
        ask = {"stage": "t", "temperature": 0.0}
        leader = threading.Thread(target=first.ask_text, args=([{"role": "user", "content": "a"}],),
                                  kwargs=ask)  # fmt: skip
        leader.start()
        deadline = time.monotonic() + 10
        while not server.received and time.monotonic() < deadline:
            time.sleep(0.005)
        time.sleep(0.05)  # the 429 is answered and the pause written
        others = [LLMClient(base_url=server.url, model="m", request_slot=slots.slot)
                  for _ in range(3)]  # fmt: skip
        threads = [threading.Thread(target=c.ask_text, args=([{"role": "user", "content": "b"}],),
                                    kwargs=ask) for c in others]  # fmt: skip
        for thread in [*threads]:
            thread.start()
        for thread in [leader, *threads]:
            thread.join(timeout=30)
        arrivals = [r.at for r in server.received]
    assert len(arrivals) == 5  # the 429, its retry, and the three others once each
    limited = arrivals[0]
    assert all(at - limited >= pause_s - 0.02 for at in arrivals[1:]), [
        round(at - limited, 3) for at in arrivals
    ]
    # without sharing, the other clients would not have waited
    with FakeOpenAIServer(
        [Status(429, headers={"Retry-After": str(pause_s)})], default=Text("ok")
    ) as server:
        alone = FileSlots(tmp_path / "alone", 4)
        lead = LLMClient(base_url=server.url, model="m", request_slot=alone.slot, max_retries=3)
        leader = threading.Thread(target=lead.ask_text, args=([{"role": "user", "content": "a"}],),
                                  kwargs={"stage": "t", "temperature": 0.0})  # fmt: skip
        other = LLMClient(
            base_url=server.url, model="m", request_slot=FileSlots(tmp_path / "b", 4).slot
        )
        leader.start()
        while not server.received:
            time.sleep(0.005)
        time.sleep(0.05)
        other.ask_text([{"role": "user", "content": "b"}], stage="t", temperature=0.0)
        leader.join(timeout=30)
        arrivals = [r.at for r in server.received]
    assert arrivals[1] - arrivals[0] < pause_s / 2  # another limiter's client went straight on


def test_the_cluster_slot_counter_pauses_and_waits_inside_the_actor():
    import asyncio

    from idfra.experiment.limiter import SlotCounter

    def wait_acquire(timeout_s: float) -> bool:
        # a thread of its own: an earlier test in this worker may leave an event loop running here
        with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
            return pool.submit(asyncio.run, counter.wait_acquire(timeout_s)).result(timeout=30)

    counter = SlotCounter(2)
    counter.pause(0.3)
    assert not counter.acquire()  # paused: not even a free slot is handed out
    started = time.monotonic()
    assert wait_acquire(5.0)
    assert time.monotonic() - started >= 0.25 and counter.held == 1
    assert wait_acquire(0.0) and not wait_acquire(0.1)


def test_the_slots_of_a_holder_that_died_are_given_back():
    from idfra.experiment.limiter import SlotCounter

    counter = SlotCounter(2)
    assert counter.acquire("task-a#1") and counter.acquire("task-b#1")
    assert not counter.acquire("task-c#1")
    counter.release_holder("task-a#1")  # its worker was lost mid-request
    assert counter.held == 1 and counter.acquire("task-c#1")
    counter.release("task-a#1")  # a late release of a forgotten holder changes nothing
    assert counter.held == 2
    counter.release("task-b#1")
    assert counter.held == 1 and counter.holders == {"task-b#1": 0, "task-c#1": 1}


def test_a_holder_that_died_gets_no_slot_from_a_call_still_waiting():
    import asyncio

    from idfra.experiment.limiter import SlotCounter

    counter = SlotCounter(1)

    async def scenario() -> tuple[bool, bool, int]:
        assert counter.acquire("task-a#1")  # one thread of task a holds the only slot
        late = asyncio.ensure_future(counter.wait_acquire(5.0, "task-a#1"))  # another waits
        other = asyncio.ensure_future(counter.wait_acquire(5.0, "task-b#1"))
        await asyncio.sleep(0.1)
        counter.release_holder("task-a#1")  # task a's worker was lost
        got_late, got_other = await asyncio.gather(late, other)
        return got_late, got_other, counter.held

    with concurrent.futures.ThreadPoolExecutor(max_workers=1) as pool:
        got_late, got_other, held = pool.submit(asyncio.run, scenario()).result(timeout=30)
    assert (got_late, got_other, held) == (False, True, 1)
    assert counter.holders == {"task-b#1": 1}
    assert not counter.acquire("task-a#1")  # a call that arrives after the death: none either
    counter.release("task-b#1")
    assert counter.acquire("task-a#2")  # the retried attempt is a holder of its own
