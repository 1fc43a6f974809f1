"""A real multi-node Ray cluster on this machine: a head with no CPUs and worker nodes, each a
raylet of its own, all on 127.0.0.1, under one private temporary directory.

The nodes live in a controller process (``python -m tests.ray_cluster``) driven over its stdin
and stdout, one JSON line each way, so that a test or benchmark can remove a node in the middle
of an experiment and the Ray state never enters the caller's process:

    with RayCluster(workers=2) as cluster:
        env = {"RAY_ADDRESS": cluster.address}
        ...
        cluster.remove_node(cluster.nodes[0]["node_id"])

Stopping is bounded: the controller shuts the cluster down, and whatever is left of it after
`STOP_TIMEOUT_S` (every process whose command line names the temporary directory, and the
controller's process group) is killed.
"""

from __future__ import annotations

import contextlib
import json
import os
import secrets
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path
from typing import Any

START_TIMEOUT_S = 120.0
COMMAND_TIMEOUT_S = 60.0
STOP_TIMEOUT_S = 60.0
NODE_OBJECT_STORE_BYTES = 80 * 1024 * 1024  # the cluster moves task outcomes, not data
ROOT = Path(__file__).resolve().parents[1]


class RayCluster:
    """A head (0 CPUs) and ``workers`` worker nodes of ``cpus`` CPUs each."""

    def __init__(self, workers: int = 2, cpus: float = 1.0) -> None:
        self.workers = workers
        self.cpus = cpus
        self.temp_dir = Path(tempfile.mkdtemp(prefix="idfra-ray-", dir="/tmp"))
        (self.temp_dir / "ray").mkdir()  # RAY_TMPDIR's "ray" folder: Ray writes, not makes, it
        self.address = ""
        self.token = secrets.token_hex(32)  # the cluster's Ray auth token (never a file in ~)
        self.nodes: list[dict[str, Any]] = []  # the worker nodes
        self.head = ""  # the head node's id
        self._process: subprocess.Popen[str] | None = None

    def __enter__(self) -> RayCluster:
        env = {k: v for k, v in os.environ.items() if not k.startswith("RAY_")}
        # RAY_TMPDIR: Ray's "current cluster" file goes here too, not to /tmp/ray where any
        # other Ray on this machine (a test's local one) would take it for its own
        env.update(RAY_AUTH_MODE="token", RAY_AUTH_TOKEN=self.token, RAY_TMPDIR=str(self.temp_dir))
        env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")])
        self._process = subprocess.Popen(
            [sys.executable, "-m", "tests.ray_cluster", str(self.temp_dir),
             str(self.workers), str(self.cpus)],
            stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True, env=env, cwd=ROOT,
            start_new_session=True,
        )  # fmt: skip
        try:
            started = self._read(START_TIMEOUT_S)
        except BaseException:
            self.stop()
            raise
        self.address = started["address"]
        self.nodes = started["nodes"]
        self.head = started["head"]
        return self

    def __exit__(self, *exc: object) -> None:
        self.stop()

    @property
    def driver_env(self) -> dict[str, str]:
        """What a driver's environment needs to join: ``--address auto`` reads RAY_ADDRESS."""
        return {"RAY_ADDRESS": self.address, "RAY_AUTH_MODE": "token", "RAY_AUTH_TOKEN": self.token}

    def remove_node(self, node_id: str) -> None:
        """Kill every process of one worker node (its raylet and its workers), at once."""
        self._send({"remove": node_id})
        self.nodes = self._read(COMMAND_TIMEOUT_S)["nodes"]

    def add_node(self) -> None:
        self._send({"add": True})
        self.nodes = self._read(COMMAND_TIMEOUT_S)["nodes"]

    def _send(self, command: dict[str, Any]) -> None:
        assert self._process is not None and self._process.stdin is not None
        self._process.stdin.write(json.dumps(command) + "\n")
        self._process.stdin.flush()

    def _read(self, timeout_s: float) -> dict[str, Any]:
        import selectors

        assert self._process is not None and self._process.stdout is not None
        selector = selectors.DefaultSelector()
        selector.register(self._process.stdout, selectors.EVENT_READ)
        deadline = time.monotonic() + timeout_s
        while True:
            left = deadline - time.monotonic()
            if left <= 0 or not selector.select(timeout=left):
                raise TimeoutError(f"the Ray cluster controller did not answer in {timeout_s} s")
            line = self._process.stdout.readline()
            if not line:
                raise RuntimeError("the Ray cluster controller ended")
            if line.startswith("{"):
                answer: dict[str, Any] = json.loads(line)
                if "error" in answer:
                    raise RuntimeError(f"the Ray cluster controller failed: {answer['error']}")
                return answer

    def stop(self) -> None:
        """Shut the cluster down, then kill what is left of it (bounded)."""
        process, self._process = self._process, None
        if process is not None:
            try:
                if process.poll() is None and process.stdin is not None:
                    process.stdin.write(json.dumps({"stop": True}) + "\n")
                    process.stdin.close()
                process.wait(timeout=STOP_TIMEOUT_S)
            except (OSError, subprocess.TimeoutExpired):
                pass
            with contextlib.suppress(ProcessLookupError):
                os.killpg(process.pid, signal.SIGKILL)
            process.wait(timeout=10)
        kill_processes_naming(str(self.temp_dir))
        shutil.rmtree(self.temp_dir, ignore_errors=True)

    def node_of_process(self, pid: int) -> str | None:
        """The worker node whose raylet started ``pid`` (a Ray worker process), if any."""
        raylets = {n["raylet_pid"]: n["node_id"] for n in self.nodes}
        while pid > 1:
            if pid in raylets:
                return str(raylets[pid])
            pid = parent_pid(pid)
        return None

    def processes(self) -> list[int]:
        """The pids of every live process whose command line names the cluster's directory."""
        return processes_naming(str(self.temp_dir))


def processes_naming(text: str) -> list[int]:
    """Live processes (not this one) whose command line contains ``text``."""
    found = []
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit() or int(entry.name) == os.getpid():
            continue
        try:
            cmdline = (entry / "cmdline").read_bytes().replace(b"\0", b" ").decode(errors="replace")
            state = (entry / "stat").read_text().split(") ", 1)[1][0]
        except OSError:
            continue
        if text in cmdline and state != "Z":
            found.append(int(entry.name))
    return found


def pid_of_local_port(port: int) -> int | None:
    """The process that owns this machine's TCP socket bound to ``port`` (a client's port)."""
    inodes = set()
    for table in ("/proc/net/tcp", "/proc/net/tcp6"):
        try:
            lines = Path(table).read_text().splitlines()[1:]
        except OSError:
            continue
        for line in lines:
            fields = line.split()
            if int(fields[1].rsplit(":", 1)[1], 16) == port:
                inodes.add(f"socket:[{fields[9]}]")
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            links = {os.readlink(fd) for fd in (entry / "fd").iterdir()}
        except OSError:
            continue
        if links & inodes:
            return int(entry.name)
    return None


def parent_pid(pid: int) -> int:
    try:
        return int((Path("/proc") / str(pid) / "stat").read_text().split(") ", 1)[1].split()[1])
    except (OSError, IndexError, ValueError):
        return 0


def kill_processes_naming(text: str) -> None:
    for pid in processes_naming(text):
        with contextlib.suppress(ProcessLookupError):
            os.kill(pid, signal.SIGKILL)


# -- the controller process ------------------------------------------------------------------
def _node_entry(node: Any) -> dict[str, Any]:
    raylet = node.all_processes["raylet"][0].process.pid
    return {"node_id": node.node_id, "raylet_pid": raylet}


def _controller(temp_dir: str, workers: int, cpus: float) -> None:
    from ray.cluster_utils import Cluster

    common = {
        "node_ip_address": "127.0.0.1",
        "object_store_memory": NODE_OBJECT_STORE_BYTES,
        "include_dashboard": False,
    }
    cluster = Cluster(
        initialize_head=True,
        head_node_args={"num_cpus": 0, "temp_dir": temp_dir, **common},
        enable_token_auth=True,  # the token comes from RAY_AUTH_TOKEN
    )
    try:
        worker_args = {
            "num_cpus": cpus,
            **{k: v for k, v in common.items() if k != "include_dashboard"},
        }
        for _ in range(workers):
            cluster.add_node(**worker_args)
        cluster.wait_for_nodes()
        nodes = lambda: [_node_entry(n) for n in cluster.worker_nodes]  # noqa: E731
        head = cluster.head_node.node_id
        print(json.dumps({"address": cluster.address, "head": head, "nodes": nodes()}), flush=True)
        for line in sys.stdin:
            command = json.loads(line)
            if "stop" in command:
                break
            try:
                if "remove" in command:
                    [node] = [n for n in cluster.worker_nodes if n.node_id == command["remove"]]
                    cluster.remove_node(node, allow_graceful=False)
                elif "add" in command:
                    cluster.add_node(**worker_args)
                    cluster.wait_for_nodes()
                print(json.dumps({"nodes": nodes()}), flush=True)
            except Exception as exc:  # the caller sees it as a failed command
                print(json.dumps({"error": f"{type(exc).__name__}: {exc}"}), flush=True)
    finally:
        cluster.shutdown()


if __name__ == "__main__":
    _controller(sys.argv[1], int(sys.argv[2]), float(sys.argv[3]))
