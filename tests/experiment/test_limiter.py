"""Model requests in flight stay within the limit across clients (lock files, or a counter
for a cluster)."""

from __future__ import annotations

import threading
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
