"""Real-time factor of ``idfra execute`` on the Table II targets, and where its time goes.

For each target (the offline Designer's plan with the target's block set): ``idfra execute``
run as a whole process with keyframes on (start-up included), its robot seconds (the time
the motions take on a UR5e) over its wall seconds; then the same build in this process, its
wall time split between physics stepping (``World.step``, the suction and protective-stop
checks included), rendering (keyframes and final views), planning (IK of every motion and
the clear-path checks) and the rest (control, bookkeeping). Whole-process figures give the
child's CPU seconds beside its wall seconds, so a figure taken under load can be read.

With ``--before SRC`` (another checkout's ``src``, e.g. ``git archive main src``), each
target's whole process also runs with ``PYTHONPATH=SRC``, alternating with this one, and
the two are printed side by side.

    nice -n 10 .venv/bin/python benchmarks/bench_realtime.py [--only giraffe house]
        [--before /tmp/base/src] [--repeat 1]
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
from collections.abc import Callable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.targets import TABLE_II, offline_designs

from idfra.sim.clearpath import PathCheck
from idfra.sim.executor import execute_plan
from idfra.sim.robot import UR5e
from idfra.sim.world import World


class Stopwatch:
    """Adds the time spent in wrapped methods, outermost calls only."""

    def __init__(self) -> None:
        self.seconds: dict[str, float] = {}
        self._depth = 0

    def wrap(self, owner: type, name: str, label: str) -> Callable[[], None]:
        original = getattr(owner, name)

        def timed(*args: Any, **kwargs: Any) -> Any:
            if self._depth:
                return original(*args, **kwargs)
            self._depth += 1
            start = time.perf_counter()
            try:
                return original(*args, **kwargs)
            finally:
                self._depth -= 1
                self.seconds[label] = self.seconds.get(label, 0.0) + time.perf_counter() - start

        setattr(owner, name, timed)
        return lambda: setattr(owner, name, original)


@dataclass(frozen=True)
class Run:
    """One ``idfra execute`` process: its robot seconds, wall seconds and CPU seconds."""

    robot_s: float
    wall_s: float
    cpu_s: float

    @property
    def factor(self) -> float:
        return self.robot_s / self.wall_s


def _children_cpu() -> float:
    usage = resource.getrusage(resource.RUSAGE_CHILDREN)
    return usage.ru_utime + usage.ru_stime


def whole_process(plan_path: Path, setname: str, out: Path, src: str | None = None) -> Run:
    """``idfra execute`` (keyframes on) in a process of its own; ``src`` on PYTHONPATH."""
    env = dict(os.environ)
    if src is not None:
        env["PYTHONPATH"] = src
    cpu = _children_cpu()
    start = time.perf_counter()
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "idfra",
            "execute",
            str(plan_path),
            "--blocks",
            setname,
            "--out",
            str(out),
            "--json",
        ],
        capture_output=True,
        text=True,
        check=False,
        timeout=900,
        env=env,
    )
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise SystemExit(f"idfra execute failed: {done.stderr.strip()}")
    robot = float(json.loads(done.stdout)["robot_seconds"])
    return Run(robot, wall, _children_cpu() - cpu)


def split(plan: Any, blockset: Any, out: Path) -> dict[str, float]:
    watch = Stopwatch()
    undo = [
        watch.wrap(World, "step", "stepping"),
        watch.wrap(UR5e, "plan_line", "planning"),
        watch.wrap(PathCheck, "first_hit", "planning"),
    ]
    cpu = time.process_time()
    try:
        result = execute_plan(plan, blockset, seed=0, out_dir=out)
    finally:
        for restore in undo:
            restore()
    parts = dict(watch.seconds)
    parts["rendering"] = result.render_seconds
    parts["wall"] = result.wall_seconds
    parts["cpu"] = time.process_time() - cpu
    parts["robot"] = result.robot_seconds
    return parts


def _best(runs: list[Run]) -> Run:
    """The run with the least CPU (the one least slowed by other processes)."""
    return min(runs, key=lambda r: r.cpu_s)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", default=None, help="block set names to run")
    parser.add_argument("--before", default=None, help="a src folder to compare with")
    parser.add_argument("--repeat", type=int, default=1, help="whole processes per target")
    parser.add_argument("--no-split", action="store_true", help="skip the in-process split")
    args = parser.parse_args()
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    head = "| target | robot s | wall s | CPU s | x real time (wall) | x real time (CPU) |"
    if args.before:
        head += " before: robot s | wall s | CPU s | x real time (wall) | x real time (CPU) |"
    print(head)
    print("|---" * (head.count("|") - 1) + "|")
    splits = []
    with tempfile.TemporaryDirectory() as tmp:
        for target, setname, plan, blockset in offline_designs(TABLE_II, args.only):
            path = Path(tmp) / f"{setname}.json"
            plan.save(path)
            now: list[Run] = []
            before: list[Run] = []
            for k in range(args.repeat):
                if args.before:
                    before.append(whole_process(path, setname, Path(tmp) / f"b{k}", args.before))
                now.append(whole_process(path, setname, Path(tmp) / f"n{k}"))
            row = [target, *_cells(_best(now))]
            if before:
                row += _cells(_best(before))
            print("| " + " | ".join(row) + " |", flush=True)
            if not args.no_split:
                splits.append((target, split(plan, blockset, Path(tmp) / f"{setname}-in")))
    if splits:
        print(
            "\n| target | in-process wall s | CPU s | stepping | rendering | planning | rest |"
            "\n|---|---|---|---|---|---|---|"
        )
    for target, parts in splits:
        rest = parts["wall"] - sum(parts.get(k, 0.0) for k in ("stepping", "rendering", "planning"))
        cells = [f"{parts[k]:.1f}" for k in ("wall", "cpu")]
        cells += [f"{parts.get(k, 0.0):.1f}" for k in ("stepping", "rendering", "planning")]
        print(f"| {target} | " + " | ".join(cells) + f" | {rest:.1f} |", flush=True)
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


def _cells(run: Run) -> list[str]:
    return [
        f"{run.robot_s:.1f}",
        f"{run.wall_s:.1f}",
        f"{run.cpu_s:.1f}",
        f"{run.factor:.1f}",
        f"{run.robot_s / run.cpu_s:.1f}",
    ]


if __name__ == "__main__":
    main()
