"""The in-process backend runs a real task into its run directory; bad worker counts are
refused. (The worker processes' backend is in test_processes.py, Ray's in test_local_ray.py
and test_cluster.py.)"""

from __future__ import annotations

import os
import socket
from pathlib import Path

import pytest

from idfra.errors import InputError
from idfra.experiment import parse_spec, plan_tasks
from idfra.experiment.backends import InProcessBackend, Submission, open_backend
from idfra.experiment.tasks import TaskSettings, is_complete


def test_in_process_backend_builds_an_offline_bloxnet_task(tmp_path: Path):
    spec = parse_spec(
        {"targets": ["giraffe"], "methods": ["bloxnet"], "runs": 1, "agent": "offline",
         "bloxnet": {"candidates": 1}}
    )  # fmt: skip
    [task] = plan_tasks(spec)
    backend = open_backend(TaskSettings.of(spec), tmp_path, 2, workers=1, address=None)
    assert isinstance(backend, InProcessBackend) and backend.started_s == 0.0
    backend.submit(Submission(task, 1))
    submission, outcome = backend.next_finished()
    assert submission.task == task and backend.pending() == 0
    assert outcome.status == "completed" and outcome.error is None
    assert (outcome.host, outcome.pid) == (socket.gethostname(), os.getpid())
    assert outcome.cost_usd == 0.0 and outcome.max_rss_mb and outcome.max_rss_mb > 0
    assert is_complete(task, tmp_path)
    assert (task.run_dir(tmp_path) / "candidates" / "00" / "render.png").is_file()


def test_zero_workers_is_bad_input(tmp_path: Path):
    spec = parse_spec({"targets": ["giraffe"], "agent": "offline"})
    with pytest.raises(InputError, match=r"--workers must be at least 1"):
        open_backend(TaskSettings.of(spec), tmp_path, 1, workers=0, address=None)


def test_the_cluster_limiter_lives_on_the_live_head_node_else_the_drivers():
    from idfra.experiment.backends import limiter_node

    worker = {"NodeID": "w1", "Alive": True, "Resources": {"CPU": 1.0, "node:127.0.0.1": 1.0}}
    head = {"NodeID": "h", "Alive": True, "Resources": {"node:__internal_head__": 1.0}}
    assert limiter_node([worker, head], "w1") == "h"
    assert limiter_node([worker, {**head, "Alive": False}], "d") == "d"  # a dead head: no
    assert limiter_node([worker], "d") == "d"
