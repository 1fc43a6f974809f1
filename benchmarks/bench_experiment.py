"""Throughput of an offline 8-task experiment: ``--workers 2`` (local Ray) against
``--workers 1`` (in process), side by side in one run; plus Ray's start-up time and the memory
per worker.

8 tasks = 2 targets (giraffe, house) × 2 methods × 2 runs, IDfRA with 2 iterations, Blox-Net
with 3 candidates, offline agents (no model); the tasks only (no evaluation). Each mode runs
in a fresh Python process, timed from its start to its exit (imports, Ray start-up and
shut-down included), as a user would wait for it; the task phase alone is printed too.
Run: .venv/bin/python benchmarks/bench_experiment.py [--iterations 2] [--candidates 3] [--repeat 1]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def one_mode(workers: int, iterations: int, candidates: int, out: Path) -> dict[str, object]:
    """Runs in the child process: the experiment's tasks, with figures of the task phase."""
    sys.path.insert(0, str(ROOT))
    from idfra.experiment import parse_spec, run_experiment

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
    lines: list[str] = []
    started = time.perf_counter()
    record = run_experiment(spec, out, workers=workers, say=lines.append)
    phase = time.perf_counter() - started
    failed = [t.error for t in record.tasks if t.status != "completed"]
    if failed:
        raise SystemExit(f"tasks failed: {failed}")
    rss = {t.worker.pid: t.worker.max_rss_mb for t in record.tasks if t.worker}
    ray_line = next((x for x in lines if x.startswith("ray: started")), None)
    return {
        "workers": workers,
        "tasks": len(record.tasks),
        "phase_s": round(phase, 2),
        "ray_startup_s": float(ray_line.split()[3]) if ray_line else 0.0,
        "task_seconds_sum": round(sum(t.seconds or 0.0 for t in record.tasks), 2),
        "worker_processes": len(rss),
        "max_rss_mb_per_worker": sorted(v for v in rss.values() if v is not None),
    }


def timed_child(workers: int, iterations: int, candidates: int) -> dict[str, object]:
    env = {k: v for k, v in os.environ.items() if k not in ("OPENAI_API_KEY", "OPENAI_BASE_URL")}
    with tempfile.TemporaryDirectory() as scratch:
        started = time.perf_counter()
        done = subprocess.run(
            [sys.executable, __file__, "--child", str(workers), "--out", scratch,
             "--iterations", str(iterations), "--candidates", str(candidates)],
            capture_output=True, text=True, timeout=1800, env=env,
        )  # fmt: skip
        wall = time.perf_counter() - started
    if done.returncode != 0:
        raise SystemExit(f"--workers {workers} failed:\n{done.stderr[-3000:]}")
    figures = json.loads(done.stdout.strip().splitlines()[-1])
    figures["wall_s"] = round(wall, 2)
    figures["tasks_per_min"] = round(60.0 * float(figures["tasks"]) / wall, 2)
    return figures


SPIN = "import time; t = time.perf_counter(); sum(i * i for i in range(12_000_000))"


def machine_parallelism() -> float:
    """What two plain CPU-bound processes gain from running at once on this machine now
    (2.0 on two idle cores): the ceiling for any two-worker speed-up."""

    def spin(count: int) -> float:
        started = time.perf_counter()
        procs = [subprocess.Popen([sys.executable, "-c", SPIN]) for _ in range(count)]
        for proc in procs:
            proc.wait(timeout=600)
        return time.perf_counter() - started

    one = spin(1)
    two = spin(2)
    return round(2 * one / two, 2)


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--iterations", type=int, default=2)
    parser.add_argument("--candidates", type=int, default=3)
    parser.add_argument("--repeat", type=int, default=1, help="alternate the modes this often")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        print(json.dumps(one_mode(args.child, args.iterations, args.candidates, args.out)))
        return
    print(f"cpus: {os.cpu_count()}  load average before: {os.getloadavg()}", flush=True)
    print(f"two plain processes at once: {machine_parallelism()}x (2.0 = two idle cores)")
    ratios = []
    for _ in range(args.repeat):
        one = timed_child(1, args.iterations, args.candidates)
        print("--workers 1:", json.dumps(one), flush=True)
        two = timed_child(2, args.iterations, args.candidates)
        print("--workers 2:", json.dumps(two), flush=True)
        ratio = float(one["wall_s"]) / float(two["wall_s"])
        phase = float(one["phase_s"]) / float(two["phase_s"])
        ratios.append(ratio)
        print(
            f"throughput --workers 2 / --workers 1: {ratio:.2f}x by wall time "
            f"({one['wall_s']} s -> {two['wall_s']} s), {phase:.2f}x over the task phase; "
            f"Ray start-up {two['ray_startup_s']} s; peak memory per worker "
            f"{two['max_rss_mb_per_worker']} MB (in process: {one['max_rss_mb_per_worker']} MB)",
            flush=True,
        )
    print(f"load average after: {os.getloadavg()}  ratios: {[round(r, 2) for r in ratios]}")
    print(f"two plain processes at once, after: {machine_parallelism()}x")


if __name__ == "__main__":
    main()
