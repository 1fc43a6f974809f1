"""The CPU share one experiment task asks Ray for, and the tasks a TaskRunner runs at once."""

from __future__ import annotations

import pytest

from idfra.experiment.backends import runner_threads, task_cpus


@pytest.mark.parametrize(
    ("agent", "cpus", "max_requests", "share"),
    [
        ("offline", 2.0, 8, 1.0),  # an offline task computes all the time
        ("llm", 0.0, 8, 1.0),  # no CPUs known: one task per CPU
        ("llm", 2.0, 8, 0.25),  # 8 LLM tasks at once on 2 CPUs
        ("llm", 2.0, 3, 0.6666),  # rounded down to Ray's 1/10000ths, so 3 fit in 2
        ("llm", 2.0, 1, 1.0),  # fewer requests than CPUs: still one task per CPU
        ("llm", 1.0, 100_000, 0.0001),  # never below Ray's smallest unit
    ],
)
def test_an_llm_task_takes_a_share_small_enough_for_every_request_slot(
    agent: str, cpus: float, max_requests: int, share: float
):
    assert task_cpus(agent, cpus, max_requests) == share


@pytest.mark.parametrize(
    ("runners", "max_requests", "threads"),
    [
        (2, 2, 3),  # three tasks per request slot: 6 at once for 2 slots
        (2, 8, 12),
        (2, 16, 24),
        (2, 3, 5),  # 9 tasks for 3 slots, rounded up per runner
        (4, 2, 3),  # more runners than slots: three tasks per runner
        (1, 1, 3),
    ],
)
def test_a_task_runner_runs_three_tasks_per_request_slot_at_once(
    runners: int, max_requests: int, threads: int
):
    assert runner_threads(runners, max_requests) == threads
