"""Throughput of an offline 8-task experiment: ``--workers 2`` (local Ray) against
``--workers 1`` (in process), side by side in one run; plus Ray's start-up time and the memory
per worker.

8 tasks = 2 targets (giraffe, house) × 2 methods × 2 runs, IDfRA with 2 iterations, Blox-Net
with 3 candidates, offline agents (no model). Results are not evaluated (tasks only).
Run: .venv/bin/python benchmarks/bench_experiment.py [--iterations 2] [--candidates 3]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from idfra.experiment import parse_spec, run_experiment  # noqa: E402


def say(message: str) -> None:
    if message.startswith("ray: started"):
        print(f"  {message}", flush=True)


def run(workers: int, iterations: int, candidates: int) -> dict[str, float]:
    spec = parse_spec(
        {
            "name": "bench",
            "targets": ["giraffe", "house"],
            "runs": 2,
            "agent": "offline",
            "idfra": {"iterations": iterations, "gif": False},
            "bloxnet": {"candidates": candidates},
        }
    )
    with tempfile.TemporaryDirectory() as scratch:
        started = time.perf_counter()
        record = run_experiment(spec, Path(scratch), workers=workers, say=say)
        wall = time.perf_counter() - started
    assert all(t.status == "completed" for t in record.tasks), [t.error for t in record.tasks]
    workers_seen = {t.worker.pid: t.worker.max_rss_mb for t in record.tasks if t.worker}
    task_seconds = sum(t.seconds or 0.0 for t in record.tasks)
    return {
        "wall_s": round(wall, 2),
        "tasks": len(record.tasks),
        "tasks_per_min": round(60.0 * len(record.tasks) / wall, 2),
        "task_seconds_sum": round(task_seconds, 2),
        "worker_processes": len(workers_seen),
        "max_rss_mb_per_worker": sorted(v for v in workers_seen.values() if v is not None),
    }


def ray_startup_s() -> float:
    import logging

    import ray

    started = time.perf_counter()
    ray.init(
        num_cpus=2,
        include_dashboard=False,
        logging_level=logging.ERROR,
        log_to_driver=False,
        _node_ip_address="127.0.0.1",
    )
    up = time.perf_counter() - started
    ray.shutdown()
    return round(up, 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--iterations", type=int, default=2)
    parser.add_argument("--candidates", type=int, default=3)
    args = parser.parse_args()
    for key in ("OPENAI_API_KEY", "OPENAI_BASE_URL"):
        os.environ.pop(key, None)
    print(f"cpus: {os.cpu_count()}  load average: {os.getloadavg()}", flush=True)
    print("ray start-up alone (2 CPUs):", ray_startup_s(), "s", flush=True)
    print("--workers 1 (in process) ...", flush=True)
    one = run(1, args.iterations, args.candidates)
    print(json.dumps(one), flush=True)
    print("--workers 2 (local Ray, start-up included) ...", flush=True)
    two = run(2, args.iterations, args.candidates)
    print(json.dumps(two), flush=True)
    print(
        f"throughput --workers 2 / --workers 1: {one['wall_s'] / two['wall_s']:.2f}x "
        f"(wall {one['wall_s']} s -> {two['wall_s']} s, 8 tasks, Ray start-up included)"
    )
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
