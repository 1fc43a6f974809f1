"""An offline experiment on a real multi-node Ray cluster made on this machine (a head with no
CPUs and ``--nodes`` worker nodes of one CPU each, tests/ray_cluster.py), through
``idfra experiment run --address auto`` with RAY_ADDRESS set, as a user would run it.

Prints the cluster's start-up time, the experiment's wall time, the tasks each node ran and
the nodes' peak worker memory; the cluster is stopped at the end (bounded) and checked gone.
Run: .venv/bin/python benchmarks/bench_cluster.py [--nodes 2] [--runs 1] [--iterations 2]
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from benchmarks.experiment_setup import driver_env  # noqa: E402
from tests.ray_cluster import RayCluster  # noqa: E402
from tests.small_set import small_set_file  # noqa: E402

SPEC = """name = "cluster-bench"
targets = [{{target = "tower", blocks = {blocks}}}, {{target = "table", blocks = {blocks}}}]
runs = {runs}
agent = "offline"
[idfra]
iterations = {iterations}
gif = false
[bloxnet]
candidates = 2
[recognition]
n = [5]
[feasibility]
targets = []
"""


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--nodes", type=int, default=2)
    parser.add_argument("--runs", type=int, default=1)
    parser.add_argument("--iterations", type=int, default=2)
    args = parser.parse_args()
    with tempfile.TemporaryDirectory() as scratch:
        folder = Path(scratch)
        blocks = small_set_file(folder)
        spec = folder / "spec.toml"
        spec.write_text(SPEC.format(blocks=json.dumps(str(blocks)),
                                    runs=args.runs, iterations=args.iterations))  # fmt: skip
        started = time.perf_counter()
        with RayCluster(workers=args.nodes, cpus=1) as cluster:
            up = time.perf_counter() - started
            print(f"cluster: head + {args.nodes} worker nodes up in {up:.1f} s", flush=True)
            env = driver_env(cluster.driver_env)
            began = time.perf_counter()
            done = subprocess.run(
                [sys.executable, "-m", "idfra", "experiment", "run", str(spec), "--out",
                 str(folder / "exp"), "--address", "auto", "--json"],
                capture_output=True, text=True, timeout=3600, env=env,
            )  # fmt: skip
            wall = time.perf_counter() - began
            left_running = cluster.processes()
        gone = not cluster.processes()
        if done.returncode != 0:
            raise SystemExit(f"the experiment failed:\n{done.stderr[-3000:]}")
        tasks = json.loads((folder / "exp" / "experiment.json").read_text())["tasks"]
    per_node = Counter(t["worker"]["node_id"][:8] for t in tasks)
    memory = sorted({t["worker"]["max_rss_mb"] for t in tasks})
    print(f"experiment: {len(tasks)} tasks in {wall:.1f} s (CLI process, evaluation included)")
    print(f"tasks per node: {dict(per_node)}  peak worker memory MB: {memory}")
    print(f"cluster processes while running: {len(left_running)}; all gone after stop: {gone}")


if __name__ == "__main__":
    main()
