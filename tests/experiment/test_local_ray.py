"""LLM tasks on a local Ray (``--workers 2``): as many run at once as
``max_concurrent_requests`` allows, as threads of one worker process per CPU."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

import pytest

from tests.cli.test_experiment import experiment_process
from tests.cli_runner import clean_env
from tests.experiment.test_cluster import llm_spec, spec_file
from tests.fake_openai_server import FakeOpenAIServer, Text, bloxnet_replies

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]
CPUS = 2
MAX_REQUESTS = 4  # the four tasks at once, as threads of the two worker processes


def test_llm_tasks_on_a_local_ray_run_as_threads_of_one_process_per_cpu(tmp_path: Path):
    with FakeOpenAIServer(default=lambda r: Text(bloxnet_replies(r), delay_s=1.0)) as server:
        body = {**llm_spec(server.url, max_requests=MAX_REQUESTS, candidates=1), "runs": 2}
        out = tmp_path / "exp"
        done = subprocess.run(
            experiment_process("run", str(spec_file(tmp_path, body)), "--out", str(out),
                               "--workers", str(CPUS), "--json"),
            capture_output=True, text=True, timeout=500,
            env=clean_env({"OPENAI_API_KEY": "sk-local-ray-test"}),
        )  # fmt: skip
        assert done.returncode == 0, done.stderr[-3000:]
        most_in_flight = server.max_in_flight
    tasks = json.loads((out / "experiment.json").read_text())["tasks"]
    assert [t["status"] for t in tasks] == ["completed"] * 4
    assert len({t["worker"]["pid"] for t in tasks}) == CPUS  # not a process per task
    assert most_in_flight == MAX_REQUESTS  # the four tasks asked at once
