"""Real-time factor of ``idfra execute`` on the Table II targets, and where its time goes.

For each target (the offline Designer's plan with the target's block set): ``idfra execute``
run as a whole process with keyframes on (start-up included), its robot seconds (the time
the motions take on a UR5e) over its wall seconds; then the same build in this process, its
wall time split between physics stepping (``World.step``, the suction and protective-stop
checks included), rendering (keyframes and final views), planning (IK of every motion and
the clear-path checks) and the rest (control, bookkeeping).

    nice -n 10 .venv/bin/python benchmarks/bench_realtime.py [--only giraffe house]
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
import tempfile
import time
from collections.abc import Callable
from pathlib import Path
from typing import Any

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import load_blockset
from idfra.sim.clearpath import PathCheck
from idfra.sim.executor import execute_plan
from idfra.sim.robot import UR5e
from idfra.sim.world import World

TARGETS = (
    ("giraffe", "giraffe"),
    ("house", "house"),
    ("jungle", "jungle"),
    ("robot", "robot"),
    ("shark", "shark"),
    ("Taj Mahal", "tajmahal"),
)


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


def whole_process(plan_path: Path, setname: str, out: Path) -> tuple[float, float]:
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
    )
    wall = time.perf_counter() - start
    if done.returncode not in (0, 1):
        raise SystemExit(f"idfra execute failed: {done.stderr.strip()}")
    return float(json.loads(done.stdout)["robot_seconds"]), wall


def split(plan: Any, blockset: Any, out: Path) -> dict[str, float]:
    watch = Stopwatch()
    undo = [
        watch.wrap(World, "step", "stepping"),
        watch.wrap(UR5e, "plan_line", "planning"),
        watch.wrap(PathCheck, "first_hit", "planning"),
    ]
    try:
        result = execute_plan(plan, blockset, seed=0, out_dir=out)
    finally:
        for restore in undo:
            restore()
    parts = dict(watch.seconds)
    parts["rendering"] = result.render_seconds
    parts["wall"] = result.wall_seconds
    parts["robot"] = result.robot_seconds
    return parts


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--only", nargs="+", default=None, help="block set names to run")
    args = parser.parse_args()
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    print(
        "| target | robot s | process wall s | x real time | in-process wall s | stepping "
        "| rendering | planning | rest |\n|---|---|---|---|---|---|---|---|---|"
    )
    designer = offline_agents().designer
    with tempfile.TemporaryDirectory() as tmp:
        for target, setname in TARGETS:
            if args.only and setname not in args.only:
                continue
            blockset = load_blockset(setname)
            plan = designer.design(Context(target=target, blockset=blockset))
            path = Path(tmp) / f"{setname}.json"
            plan.save(path)
            robot, wall = whole_process(path, setname, Path(tmp) / f"{setname}-cli")
            parts = split(plan, blockset, Path(tmp) / f"{setname}-in")
            rest = parts["wall"] - sum(
                parts.get(k, 0.0) for k in ("stepping", "rendering", "planning")
            )
            print(
                f"| {target} | {robot:.1f} | {wall:.1f} | {robot / wall:.1f} | {parts['wall']:.1f} "
                + " | ".join(
                    f"{parts.get(k, 0.0):.1f}" for k in ("stepping", "rendering", "planning")
                )
                + f" | {rest:.1f} |",
                flush=True,
            )
    print(f"load average {' '.join(f'{v:.2f}' for v in os.getloadavg())}")


if __name__ == "__main__":
    main()
