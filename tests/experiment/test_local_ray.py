"""LLM tasks on a local Ray (``--workers 2 --backend ray``): as many run at once as
``max_concurrent_requests`` allows, as threads of one worker process per CPU; a worker process
killed in the middle of a task is started again and the task retried. (The same behaviours of
the default local backend, forked worker processes, are in test_processes.py.)"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.cli.test_experiment import experiment_process
from tests.cli_runner import clean_env
from tests.experiment.test_cluster import llm_spec, spec_file
from tests.fake_openai_server import FakeOpenAIServer, Text, bloxnet_replies, last_user_text

pytestmark = [pytest.mark.slow, pytest.mark.timeout(600)]
CPUS = 2
MAX_REQUESTS = 4  # the four tasks at once, as threads of the two worker processes
RUNNER = "ray::TaskRunner"  # a TaskRunner actor's process title


def test_llm_tasks_on_a_local_ray_run_as_threads_of_one_process_per_cpu(tmp_path: Path):
    with FakeOpenAIServer(default=lambda r: Text(bloxnet_replies(r), delay_s=1.0)) as server:
        body = {**llm_spec(server.url, max_requests=MAX_REQUESTS, candidates=1), "runs": 2}
        out = tmp_path / "exp"
        done = subprocess.run(
            experiment_process("run", str(spec_file(tmp_path, body)), "--out", str(out),
                               "--workers", str(CPUS), "--backend", "ray", "--json"),
            capture_output=True, text=True, timeout=500,
            env=clean_env({"OPENAI_API_KEY": "sk-local-ray-test"}),
        )  # fmt: skip
        assert done.returncode == 0, done.stderr[-3000:]
        most_in_flight = server.max_in_flight
    tasks = json.loads((out / "experiment.json").read_text())["tasks"]
    assert [t["status"] for t in tasks] == ["completed"] * 4
    assert len({t["worker"]["pid"] for t in tasks}) == CPUS  # not a process per task
    assert most_in_flight == MAX_REQUESTS  # the four tasks asked at once


def descendants(root: int) -> dict[int, str]:
    """The live descendants of process ``root``: their command lines, by pid."""
    parents: dict[int, int] = {}
    commands: dict[int, str] = {}
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                stat = (entry / "stat").read_text().rsplit(") ", 1)[1]
                command = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode()
            except (OSError, IndexError, UnicodeDecodeError):
                continue
            parents[int(entry.name)] = int(stat.split()[1])
            commands[int(entry.name)] = command
    found = {}
    for pid, command in commands.items():
        ancestor = parents.get(pid, 0)
        while ancestor > 1 and ancestor != root:
            ancestor = parents.get(ancestor, 0)
        if ancestor == root:
            found[pid] = command
    return found


def in_session(session: int) -> list[int]:
    """The live processes of a session (Ray starts none in a session of its own)."""
    found = []
    for entry in Path("/proc").iterdir():
        if entry.name.isdigit():
            try:
                if os.getsid(int(entry.name)) == session:
                    found.append(int(entry.name))
            except OSError:
                continue
    return found


def test_a_task_runner_killed_mid_task_is_restarted_and_its_task_retried(tmp_path: Path):
    def asked_for(target: str) -> bool:
        return any(target in last_user_text(r).lower() for r in server.requests)

    def reply(request: dict) -> Text:
        return Text(bloxnet_replies(request), delay_s=0.3)

    with FakeOpenAIServer(default=reply) as server:
        body = llm_spec(server.url, max_requests=2, candidates=1)  # a task on each runner
        out = tmp_path / "exp"
        process = subprocess.Popen(
            experiment_process("run", str(spec_file(tmp_path, body)), "--out", str(out),
                               "--workers", str(CPUS), "--backend", "ray", "--json"),
            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, start_new_session=True,
            env=clean_env({"OPENAI_API_KEY": "sk-local-ray-test"}),
        )  # fmt: skip
        try:
            deadline = time.monotonic() + 300
            while not (asked_for("giraffe") and asked_for("zebra")):  # both tasks under way
                assert process.poll() is None and time.monotonic() < deadline, "no requests"
                time.sleep(0.05)
            runners = sorted(p for p, c in descendants(process.pid).items() if RUNNER in c)
            assert len(runners) == CPUS
            os.kill(runners[0], signal.SIGKILL)
            stdout, stderr = process.communicate(timeout=400)
        finally:
            if process.poll() is None:
                process.kill()
                process.communicate(timeout=30)
    deadline = time.monotonic() + 30  # the driver stopped its Ray: every process goes
    while in_session(process.pid) and time.monotonic() < deadline:
        time.sleep(0.2)
    assert in_session(process.pid) == []
    tasks = json.loads((out / "experiment.json").read_text())["tasks"]
    assert process.returncode == 0, f"{stderr[-3000:]}\n{tasks}"
    assert [t["status"] for t in tasks] == ["completed"] * 2, stdout[-2000:]
    assert sorted(t["attempts"] for t in tasks) == [1, 2]  # the killed runner's task, again
    assert runners[0] not in {t["worker"]["pid"] for t in tasks}  # rerun in a live process
