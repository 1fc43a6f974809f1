"""Experiments on a real multi-node Ray cluster (a head with no CPUs and two worker nodes of one
CPU each, on this machine): ``--address`` finds it, tasks spread over the nodes and say which
ran them, the results equal a local run's, the request limiter holds across nodes (its actor on
the head node), a worker node lost in the middle of a task costs neither finished work nor a
paid answer, and a killed driver's command run again resumes.

The cluster is made once for the module and stopped at its end (bounded; every process it
started is checked gone).
"""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Iterator
from pathlib import Path
from typing import Any

import pytest

from idfra.experiment import parse_spec, plan_tasks, run_experiment
from tests.cli.test_experiment import experiment_process
from tests.cli_runner import clean_env
from tests.fake_openai_server import FakeOpenAIServer, Text, bloxnet_replies
from tests.ray_cluster import RayCluster, pid_of_local_port
from tests.small_set import small_set_file

pytestmark = [pytest.mark.slow, pytest.mark.timeout(900)]
RUN_TIMEOUT_S = 420
ITERATIONS = 3  # of the IDfRA tasks a node is lost under


@pytest.fixture(scope="module")
def cluster() -> Iterator[RayCluster]:
    with RayCluster(workers=2, cpus=1) as made:
        yield made
    assert made.processes() == []  # every process of the cluster is gone


def toml_value(value: Any) -> str:
    if isinstance(value, dict):
        return "{" + ", ".join(f"{k} = {toml_value(v)}" for k, v in value.items()) + "}"
    if isinstance(value, list):
        return "[" + ", ".join(toml_value(v) for v in value) + "]"
    return json.dumps(value)  # strings, numbers and booleans are written alike


def spec_file(folder: Path, body: dict[str, Any]) -> Path:
    """The spec as a TOML file: top-level keys, then a table per section."""
    lines = [f"{k} = {toml_value(v)}" for k, v in body.items() if not isinstance(v, dict)]
    for section, values in body.items():
        if isinstance(values, dict):
            lines += [f"[{section}]", *(f"{k} = {toml_value(v)}" for k, v in values.items())]
    path = folder / "spec.toml"
    path.write_text("\n".join(lines) + "\n")
    return path


def small_blocks(folder: Path) -> str:
    return str(small_set_file(folder))


def offline_spec(folder: Path, *, runs: int, methods: list[str], iterations: int) -> dict:
    blocks = small_blocks(folder)
    return {
        "name": "cluster",
        "targets": [{"target": "tower", "blocks": blocks}, {"target": "table", "blocks": blocks}],
        "methods": methods,
        "runs": runs,
        "agent": "offline",
        "idfra": {"iterations": iterations, "gif": False},
        "bloxnet": {"candidates": 2, "corrections": 1},
        "recognition": {"n": [5]},
        "feasibility": {"targets": []},
    }


def llm_spec(base_url: str, *, max_requests: int, candidates: int) -> dict:
    return {
        "name": "cluster-llm",
        "targets": ["giraffe", {"target": "Zebra", "blocks": "giraffe"}],
        "methods": ["bloxnet"],
        "runs": 1,
        "agent": "llm",
        "model": "gpt-4o",
        "base_url": base_url,
        "max_concurrent_requests": max_requests,
        "bloxnet": {"candidates": candidates, "corrections": 0},
        "recognition": {"n": [5], "trials": 1},
        "feasibility": {"targets": []},
    }


def run_cli(spec: Path, out: Path, address: str, env: dict[str, str]) -> subprocess.Popen[str]:
    return subprocess.Popen(
        experiment_process("run", str(spec), "--out", str(out), "--address", address, "--json"),
        stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=clean_env(env),
        start_new_session=True,
    )  # fmt: skip


def finish(process: subprocess.Popen[str]) -> tuple[int, str, str]:
    try:
        out, err = process.communicate(timeout=RUN_TIMEOUT_S)
    except subprocess.TimeoutExpired:
        process.kill()
        out, err = process.communicate(timeout=30)
    return process.returncode, out, err


def record_of(out: Path) -> dict:
    return json.loads((out / "experiment.json").read_text())


def designs(root: Path) -> dict[str, str]:
    """Every plan file of every run directory, by its path under ``root``."""
    return {
        str(p.relative_to(root)): p.read_text() for p in sorted((root / "runs").rglob("*plan.json"))
    }


def finished_iteration_files(folders: list[Path]) -> dict[Path, int]:
    """Every file of the runs' complete iterations, with its modification time (ns)."""
    return {
        p: p.stat().st_mtime_ns
        for f in folders
        for d in (f / "iterations").iterdir()
        if (d / "iteration.json").is_file()
        for p in d.iterdir()
    }


def test_an_offline_experiment_on_the_cluster_spreads_over_nodes_and_equals_a_local_run(
    cluster: RayCluster, tmp_path: Path
):
    body = offline_spec(tmp_path, runs=1, methods=["idfra", "bloxnet"], iterations=2)
    out = tmp_path / "cluster"
    # --address auto reads RAY_ADDRESS, as ray.init does; the cluster is on loopback
    code, stdout, stderr = finish(run_cli(spec_file(tmp_path, body), out, "auto",
                                          cluster.driver_env))  # fmt: skip
    assert code == 0, stderr[-3000:]
    assert json.loads(stdout)["tasks"] == {"total": 4, "completed": 4, "failed": 0}
    tasks = record_of(out)["tasks"]
    nodes = {t["worker"]["node_id"] for t in tasks}
    assert nodes <= {n["node_id"] for n in cluster.nodes} and len(nodes) == 2
    assert [t["attempts"] for t in tasks] == [1, 1, 1, 1]
    local = tmp_path / "local"
    run_experiment(parse_spec(body), local)  # in this process, no Ray
    assert designs(out) == designs(local) and designs(local)
    for task in plan_tasks(parse_spec(body)):
        name = "run.json" if task.method == "idfra" else "bloxnet.json"
        mine, theirs = (json.loads((task.run_dir(r) / name).read_text()) for r in (out, local))
        key = "selected_iteration" if task.method == "idfra" else "selected_candidate"
        assert mine[key] == theirs[key]


def test_the_request_limiter_holds_across_the_nodes(cluster: RayCluster, tmp_path: Path):
    with FakeOpenAIServer(default=lambda r: Text(bloxnet_replies(r), delay_s=0.25)) as server:
        body = llm_spec(server.url, max_requests=2, candidates=3)
        env = {k: v for k, v in cluster.driver_env.items() if k != "RAY_ADDRESS"}
        env["OPENAI_API_KEY"] = "sk-cluster-test"
        process = run_cli(spec_file(tmp_path, body), tmp_path / "exp", cluster.address, env)
        code, _, stderr = finish(process)
        assert code == 0, stderr[-3000:]
        # 2 tasks x 3 candidates x (4 design calls, guesses, rating), then Table I's 2 rankings
        assert len(server.requests) == 2 * 3 * 6 + 2
        assert server.max_in_flight == 2  # six candidates asked at once, two let through
    tasks = record_of(tmp_path / "exp")["tasks"]
    assert len({t["worker"]["node_id"] for t in tasks}) == 2  # one task on each node at once
    assert all(t["cost_usd"] > 0 and t["attempts"] == 1 for t in tasks)


PLACEMENTS = 4  # limiters made in a row (Ray's soft placement put one in three on a worker)
WHERE_LIMITERS_LIVE = f"""
import json, sys
import ray
from idfra.experiment import parse_spec
from idfra.experiment.backends import RayBackend, cluster_limiter
from idfra.experiment.tasks import TaskSettings

settings = TaskSettings.of(parse_spec({{"targets": ["giraffe"], "agent": "offline"}}))
backend = RayBackend(settings, __import__("pathlib").Path(sys.argv[1]), 2, workers=1,
                     address="auto")
limiters = [backend.limiter] + [cluster_limiter(2) for _ in range({PLACEMENTS} - 1)]
where = lambda counter: ray.get_runtime_context().get_node_id()
print(json.dumps([ray.get(l.actor.__ray_call__.remote(where), timeout=60) for l in limiters]))
backend.close()
"""


def test_the_request_limiter_lives_on_the_head_node(cluster: RayCluster, tmp_path: Path):
    """Not on a worker node, whose loss would take every task's request count with it."""
    done = subprocess.run(
        [sys.executable, "-c", WHERE_LIMITERS_LIVE, str(tmp_path)], capture_output=True,
        text=True, timeout=RUN_TIMEOUT_S, env=clean_env(cluster.driver_env),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert json.loads(done.stdout.splitlines()[-1]) == [cluster.head] * PLACEMENTS


def wait_for(condition: Any, process: subprocess.Popen[str], what: str, limit_s: float) -> None:
    deadline = time.monotonic() + limit_s
    while not condition():
        assert process.poll() is None, f"the experiment ended before {what}"
        assert time.monotonic() < deadline, f"no {what} within {limit_s} s"
        time.sleep(0.05)


def test_a_worker_node_lost_mid_task_costs_no_finished_iteration(
    cluster: RayCluster, tmp_path: Path
):
    body = offline_spec(tmp_path, runs=1, methods=["idfra"], iterations=ITERATIONS)
    out = tmp_path / "exp"
    folders = [t.run_dir(out) for t in plan_tasks(parse_spec(body))]

    def both_partial() -> bool:
        return all(
            (f / "iterations" / "00" / "iteration.json").is_file()
            and not (f / "final_plan.json").is_file()  # run.json is written as it goes
            for f in folders
        )

    process = run_cli(spec_file(tmp_path, body), out, "auto", cluster.driver_env)
    try:
        wait_for(both_partial, process, "two partial runs", RUN_TIMEOUT_S)
        done_at_kill = finished_iteration_files(folders)
        lost, kept = cluster.nodes[0]["node_id"], cluster.nodes[1]["node_id"]
        cluster.remove_node(lost)
        code, stdout, stderr = finish(process)
    finally:
        if process.poll() is None:
            process.kill()
        cluster.add_node()  # two worker nodes again for the module's other tests
    assert code == 0, stderr[-3000:]
    summary = json.loads((out / "results" / "summary.json").read_text())
    assert summary["tasks"] == {"total": 2, "completed": 2, "failed": 0}, stdout[-2000:]
    tasks = record_of(out)["tasks"]
    assert sorted(t["attempts"] for t in tasks) == [1, 2]  # the lost one ran again, once
    assert {t["worker"]["node_id"] for t in tasks} == {kept}  # elsewhere: the node that is left
    # the finished iterations of the lost task were kept, not redone
    assert {p: p.stat().st_mtime_ns for p in done_at_kill} == done_at_kill
    for folder in folders:
        summary = json.loads((folder / "run.json").read_text())
        assert [i["index"] for i in summary["iterations"]] == list(range(ITERATIONS))


def test_a_driver_killed_mid_experiment_and_run_again_resumes_on_the_cluster(
    cluster: RayCluster, tmp_path: Path
):
    body = offline_spec(tmp_path, runs=1, methods=["idfra"], iterations=ITERATIONS)
    out = tmp_path / "exp"
    spec = spec_file(tmp_path, body)
    folders = [t.run_dir(out) for t in plan_tasks(parse_spec(body))]

    def both_partial() -> bool:
        return all((f / "iterations" / "00" / "iteration.json").is_file() for f in folders)

    process = run_cli(spec, out, "auto", cluster.driver_env)
    try:
        wait_for(both_partial, process, "two partial runs", RUN_TIMEOUT_S)
    finally:
        os.killpg(process.pid, signal.SIGKILL)  # the driver and all it started, at once
        process.wait(timeout=30)
    done_at_kill = finished_iteration_files(folders)
    assert not all((f / "final_plan.json").is_file() for f in folders)  # killed mid-way
    code, stdout, stderr = finish(run_cli(spec, out, "auto", cluster.driver_env))
    assert code == 0, stderr[-3000:]
    assert json.loads(stdout)["tasks"] == {"total": 2, "completed": 2, "failed": 0}
    tasks = record_of(out)["tasks"]
    assert [t["attempts"] for t in tasks] == [1, 1]
    assert {t["worker"]["node_id"] for t in tasks} <= {n["node_id"] for n in cluster.nodes}
    # the iterations complete at the kill were kept, the rest were run once
    assert {p: p.stat().st_mtime_ns for p in done_at_kill} == done_at_kill
    for folder in folders:
        summary = json.loads((folder / "run.json").read_text())
        assert [i["index"] for i in summary["iterations"]] == list(range(ITERATIONS))


def test_a_worker_node_lost_mid_request_asks_no_paid_answer_again(
    cluster: RayCluster, tmp_path: Path
):
    held = threading.Event()
    release = threading.Event()
    state = {"seen": 0}
    lock = threading.Lock()

    def reply(request: dict) -> Text:
        with lock:
            state["seen"] += 1
            hold = state["seen"] == 8  # mid-task: the first task's design answers are paid for
        if hold:
            held.set()
            release.wait(timeout=120)
        return Text(bloxnet_replies(request))

    with FakeOpenAIServer(default=reply) as server:
        # one request in flight at a time: at the kill, the held one is the only one unanswered
        body = llm_spec(server.url, max_requests=1, candidates=2)
        env = {**cluster.driver_env, "OPENAI_API_KEY": "sk-cluster-test"}
        out = tmp_path / "exp"
        process = run_cli(spec_file(tmp_path, body), out, "auto", env)
        try:
            deadline = time.monotonic() + RUN_TIMEOUT_S
            while not held.wait(timeout=0.5):
                assert process.poll() is None and time.monotonic() < deadline, "nothing held"
            sender = pid_of_local_port(server.received[-1].client_port)
            assert sender is not None
            lost = cluster.node_of_process(sender)
            assert lost is not None, "the held request came from no worker node"
            os.kill(sender, signal.SIGKILL)  # a worker outlives its raylet while it waits
            cluster.remove_node(lost)
            release.set()
            code, stdout, stderr = finish(process)
        finally:
            release.set()
            if process.poll() is None:
                process.kill()
            cluster.add_node()
        assert code == 0, (stdout + stderr)[-3000:] + json.dumps(record_of(out)["tasks"])
        bodies = server.requests
    # 2 tasks x 2 candidates x 6 calls and 2 rankings, plus the one unanswered at the kill
    assert len(bodies) == 2 * 2 * 6 + 2 + 1
    tasks = record_of(out)["tasks"]
    assert sorted(t["attempts"] for t in tasks) == [1, 2]
    assert all(t["status"] == "completed" for t in tasks)
    # the held request was asked again, and nothing else: every answer the lost task had
    # been paid for was replayed from its run's cache
    from idfra.llm import read_transcript

    paid = sum(not e.get("cached") for t in tasks for e in read_transcript(out / t["run_dir"]))
    assert paid == 2 * 2 * 6  # each task's calls paid once, whatever the kill interrupted
