"""Trials: the same outcome per seed whatever the worker count or start method."""

from __future__ import annotations

import multiprocessing
import sys
import threading

import pytest

from idfra.blocks import load_blockset
from idfra.plan import parse_plan
from idfra.sim import trials
from idfra.sim.trials import live_bullet_clients, run_trials
from idfra.sim.world import World

PLAN = parse_plan(
    [
        {
            "shape": "cuboid",
            "dimensions": {"x": 25, "y": 25, "z": 50},
            "position": {"x": 0, "y": 0},
        },
        {
            "shape": "cuboid",
            "dimensions": {"x": 50, "y": 25, "z": 25},
            "position": {"x": 0, "y": 60},
            "yaw": 45,
        },
    ],
    source="test",
)
HOUSE = load_blockset("house")


def test_outcomes_per_seed_do_not_depend_on_the_worker_count():
    alone = threading.active_count() == 1 and live_bullet_clients() == 0
    if sys.platform.startswith("linux") and alone:
        assert trials._context().get_start_method() == "fork"  # no client alive here
    one = run_trials(PLAN, HOUSE, n=3, seed=4, workers=1)
    two = run_trials(PLAN, HOUSE, n=3, seed=4, workers=2)
    assert [t.seed for t in two.per_trial] == [4, 5, 6]
    assert one.per_trial == two.per_trial  # errors to the micrometre, events, in seed order
    assert all(e is not None for t in one.per_trial for e in t.errors_mm)
    assert one.to_json() == two.to_json()
    assert set(one.to_json()["per_trial"][0]) == {
        "seed",
        "success",
        "blocks_correct",
        "blocks_total",
    }


@pytest.mark.skipif(
    "forkserver" not in multiprocessing.get_all_start_methods(), reason="no forkserver here"
)
def test_a_live_client_here_means_forkserver_workers_with_the_same_outcomes():
    one = run_trials(PLAN, HOUSE, n=2, seed=7, workers=1)
    with World():
        assert live_bullet_clients() >= 1
        assert trials._context().get_start_method() == "forkserver"
        two = run_trials(PLAN, HOUSE, n=2, seed=7, workers=2)
    assert one.per_trial == two.per_trial
