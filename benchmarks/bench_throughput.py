"""Throughput of an LLM experiment bound by the model server: a scripted server answers every
call after a fixed delay, and the wall time is set against the bound
max(calls x delay / max_concurrent_requests, CPU work / cores).

The spec: 4 targets x 2 methods (IDfRA, Blox-Net) x 2 runs, IDfRA with 3 iterations, Blox-Net
with 2 candidates and no corrections, on a three-block set (quick robot builds), ``agent =
"llm"``, with ``--workers`` (2) on each ``--backend`` side by side: worker processes forked from
the driver (``processes``, the default of ``--workers K``) and a local Ray of that many CPUs
(``ray``). Each setting runs in a fresh Python process;
"CPU work" is measured, not assumed: the CPU time of one more run of the same spec in a
single process (``--workers 1``, no Ray) against a server that answers at once (or
``--cpu-s`` from an earlier run). The same script runs main's code for the "before" column:
``PYTHONPATH=/path/to/main/src python benchmarks/bench_throughput.py --cpu-s S``.

Run: .venv/bin/python benchmarks/bench_throughput.py [--delay 1] [--requests 2 8 16]
[--backend processes ray]
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path
from typing import Any

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
from benchmarks.experiment_setup import driver_env  # noqa: E402
from tests.small_set import small_set_file, small_set_replies  # noqa: E402

TARGETS = ("tower", "table", "bench", "stool")


def spec_body(blocks: Path, base_url: str, max_requests: int) -> dict[str, Any]:
    return {
        "name": "throughput",
        "targets": [{"target": t, "blocks": str(blocks)} for t in TARGETS],
        "methods": ["idfra", "bloxnet"],
        "runs": 2,
        "agent": "llm",
        "model": "gpt-4o",
        "base_url": base_url,
        "max_concurrent_requests": max_requests,
        "idfra": {"iterations": 3, "gif": False},
        "bloxnet": {"candidates": 2, "corrections": 0},
    }


@dataclass
class ProcessTimes:
    """One process's figures so far: CPU seconds, and seconds its threads were ready to run
    but waited for a core (other processes had them)."""

    name: str
    cpu_s: float
    ready_s: float


def _ready_s(pid: int) -> float:
    """Run-queue wait of the live threads of ``pid`` (schedstat's second field, ns)."""
    total = 0
    for thread in Path(f"/proc/{pid}/task").glob("*"):
        try:
            total += int((thread / "schedstat").read_text().split()[1])
        except (OSError, IndexError, ValueError):
            continue
    return total / 1e9


def _descendants(root_pid: int) -> dict[int, ProcessTimes]:
    """The figures of every live descendant of ``root_pid`` (worker processes, Ray's), by pid."""
    tick = os.sysconf("SC_CLK_TCK")
    parents: dict[int, int] = {}
    stats: dict[int, tuple[str, list[str]]] = {}
    for entry in Path("/proc").iterdir():
        if not entry.name.isdigit():
            continue
        try:
            name, stat = (entry / "stat").read_text().split(" (", 1)[1].rsplit(") ", 1)
        except (OSError, IndexError, ValueError):
            continue
        fields = stat.split()
        parents[int(entry.name)] = int(fields[1])
        stats[int(entry.name)] = (name, fields)
    found = {}
    for pid, (name, fields) in stats.items():
        ancestor = parents.get(pid, 0)
        while ancestor > 1 and ancestor != root_pid:
            ancestor = parents.get(ancestor, 0)
        if ancestor == root_pid:
            cpu = (int(fields[11]) + int(fields[12])) / tick
            found[pid] = ProcessTimes(name, cpu, _ready_s(pid))
    return found


class CpuSampler:
    """The CPU time of this process's descendants, sampled until stopped (a process's last
    figure before it ends is the one kept)."""

    def __init__(self, every_s: float = 0.5) -> None:
        import threading

        self.seen: dict[int, ProcessTimes] = {}
        self._stop = threading.Event()
        self._thread = threading.Thread(target=self._run, args=(every_s,), daemon=True)
        self._thread.start()

    def _run(self, every_s: float) -> None:
        while not self._stop.wait(every_s):
            self.seen.update(_descendants(os.getpid()))

    def stop(self) -> tuple[dict[str, float], float]:
        """CPU seconds by process name (Ray names its workers by what they run), and the
        seconds their threads (and this process's) were ready to run but waited for a core
        that other processes had: about 0 on a quiet machine."""
        self._stop.set()
        self._thread.join(timeout=10)
        by_name: dict[str, float] = {}
        for seen in self.seen.values():
            by_name[seen.name] = round(by_name.get(seen.name, 0.0) + seen.cpu_s, 1)
        ready = _ready_s(os.getpid()) + sum(seen.ready_s for seen in self.seen.values())
        return by_name, round(ready, 1)


def child(
    max_requests: int, workers: int, backend: str, delay_s: float, out: Path, result: Path
) -> None:
    """Runs in a fresh process: the tasks (no evaluation), against the scripted server."""
    from tests.fake_openai_server import FakeOpenAIServer, Text

    from idfra.experiment import parse_spec, run_experiment

    blocks = small_set_file(out.parent)
    os.environ["OPENAI_API_KEY"] = "sk-bench"
    with FakeOpenAIServer(default=lambda r: Text(small_set_replies(r), delay_s=delay_s)) as server:
        spec = parse_spec(spec_body(blocks, server.url, max_requests))
        sampler = CpuSampler()
        started = time.perf_counter()
        record = run_experiment(spec, out, workers=workers, local=backend)  # type: ignore[arg-type]
        wall = time.perf_counter() - started
        workers_cpu, waited = sampler.stop()
        calls, peak = len(server.requests), server.max_in_flight
    failed = [t.error for t in record.tasks if t.status != "completed"]
    if failed:
        raise SystemExit(f"tasks failed: {failed}")
    own = resource.getrusage(resource.RUSAGE_SELF)
    cpu = own.ru_utime + own.ru_stime  # all of the work with --workers 1 (in this process)
    figures = {"backend": backend if workers > 1 else "in process",
               "max_concurrent_requests": max_requests, "workers": workers, "tasks":
               len(record.tasks), "calls": calls, "most_in_flight": peak,
               "wall_s": round(wall, 1), "cpu_s": round(cpu, 1),
               "spent_cpu_s": round(cpu + sum(workers_cpu.values()), 1),
               "workers_cpu_s": workers_cpu, "waited_for_cpu_s": waited}  # fmt: skip
    result.write_text(json.dumps(figures))  # a file: the simulator may hold this stdout


def measure(
    max_requests: int, workers: int, backend: str, delay_s: float, cpu_s: float
) -> dict[str, Any]:
    env = driver_env()
    with tempfile.TemporaryDirectory() as scratch:
        result = Path(scratch) / "result.json"
        done = subprocess.run(
            [sys.executable, __file__, "--child", str(max_requests), "--workers", str(workers),
             "--backend", backend, "--delay", str(delay_s), "--out", str(Path(scratch) / "exp"),
             "--result", str(result)],
            capture_output=True, text=True, timeout=3600, env=env,
        )  # fmt: skip
        if done.returncode != 0 or not result.is_file():
            raise SystemExit(
                f"{backend}, max_concurrent_requests {max_requests} failed:\n{done.stderr[-3000:]}"
            )
        figures: dict[str, Any] = json.loads(result.read_text())
    if cpu_s <= 0:
        return figures
    figures["cpu_s"] = cpu_s
    cores = os.cpu_count() or 1
    bound = max(figures["calls"] * delay_s / max_requests, cpu_s / cores)
    figures["bound_s"] = round(bound, 1)
    figures["wall_over_bound"] = round(figures["wall_s"] / bound, 2)
    return figures


def main() -> None:
    parser = argparse.ArgumentParser(description=(__doc__ or "").splitlines()[0])
    parser.add_argument("--delay", type=float, default=1.0, help="the server's seconds per answer")
    parser.add_argument("--requests", type=int, nargs="+", default=[2, 8, 16])
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument(
        "--backend", nargs="+", choices=("processes", "ray"), default=["processes", "ray"],
        help="the backends of --workers K, run side by side for each setting",
    )  # fmt: skip
    parser.add_argument("--cpu-s", type=float, help="CPU work of the spec, measured before")
    parser.add_argument("--child", type=int, help=argparse.SUPPRESS)
    parser.add_argument("--out", type=Path, help=argparse.SUPPRESS)
    parser.add_argument("--result", type=Path, help=argparse.SUPPRESS)
    args = parser.parse_args()
    if args.child is not None:
        child(args.child, args.workers, args.backend[0], args.delay, args.out, args.result)
        return
    import idfra

    print(f"code: {Path(idfra.__file__).parents[1]}  cpus: {os.cpu_count()}  "
          f"load average before: {os.getloadavg()}", flush=True)  # fmt: skip
    if args.cpu_s is None:
        reference = measure(args.requests[0], 1, "processes", 0.0, 0.0)
        print("CPU work (in process, no delay):", json.dumps(reference), flush=True)
        args.cpu_s = float(reference["cpu_s"])
    rows = []
    for max_requests in args.requests:
        for backend in args.backend:  # side by side: the same load for both
            figures = measure(max_requests, args.workers, backend, args.delay, args.cpu_s)
            print(json.dumps(figures), flush=True)
            rows.append(figures)
    print("\n| backend | max_concurrent_requests | calls | most in flight | CPU work s "
          "| bound s | wall s | wall / bound | CPU spent s (driver + workers) "
          "| waited for a core s |")  # fmt: skip
    print("|---|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        cells = ("backend", "max_concurrent_requests", "calls", "most_in_flight", "cpu_s",
                 "bound_s", "wall_s", "wall_over_bound", "spent_cpu_s",
                 "waited_for_cpu_s")  # fmt: skip
        print("| " + " | ".join(str(r[c]) for c in cells) + " |")
    print(f"load average after: {os.getloadavg()}")


if __name__ == "__main__":
    main()
