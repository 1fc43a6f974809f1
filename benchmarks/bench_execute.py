"""Speed of a robot build: a 10-block plan with and without the GIF, and trials on 1 vs 2 workers.

Prints wall time, simulated time, real-time factor, and the share of wall time spent rendering
(the rest is physics stepping, IK and control). Targets (issue 3, one core): ≥ 10× real time
without the GIF, the GIF costing at most 2× wall, ≥ 1.7× trial throughput with 2 workers.

    .venv/bin/python benchmarks/bench_execute.py [--trials 10] [--repeat 3]

With ``--repeat K`` every measurement is taken K times and the median is printed (the 1-
and 2-worker runs alternate, so a load that comes and goes hits both alike); the load
average is printed too, since other processes on a 2-core machine distort every figure.
"""

from __future__ import annotations

import argparse
import os
import statistics
import tempfile
import time
from pathlib import Path

from idfra.blocks import load_blockset
from idfra.plan import parse_plan
from idfra.sim.executor import execute_plan
from idfra.sim.trials import run_trials


def _cuboid(x, y, z, px, py, yaw=0.0):
    return {
        "shape": "cuboid",
        "dimensions": {"x": x, "y": y, "z": z},
        "position": {"x": px, "y": py},
        "yaw": yaw,
    }


# A house from the `house` set: four posts, a roof slab, things on it, a laid-down beam (one
# re-orientation) and a yawed bar beside it. Ten blocks.
TEN_BLOCKS = [
    _cuboid(25, 25, 50, 32.5, 22.5),
    _cuboid(25, 25, 50, 32.5, -22.5),
    _cuboid(25, 25, 50, -32.5, 22.5),
    _cuboid(25, 25, 50, -32.5, -22.5),
    _cuboid(90, 70, 20, 0, 0),
    _cuboid(25, 25, 25, 20, 0),
    _cuboid(25, 25, 25, -20, 0, yaw=45),
    _cuboid(50, 25, 25, 0, -70),
    _cuboid(25, 25, 25, 0, -70),
    _cuboid(100, 25, 25, 0, 75, yaw=-10),
]


def _load() -> str:
    return "load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--repeat", type=int, default=1)
    args = parser.parse_args()
    plan = parse_plan(TEN_BLOCKS, source="bench")
    blockset = load_blockset("house")
    print(f"before: {_load()} ({os.cpu_count()} CPUs)")
    runs: dict[str, list] = {"no GIF": [], "GIF": []}
    with tempfile.TemporaryDirectory() as tmp:
        for k in range(args.repeat):
            for label, gif in (("no GIF", False), ("GIF", True)):
                out = Path(tmp) / f"{label}-{k}"
                runs[label].append(execute_plan(plan, blockset, seed=0, out_dir=out, gif=gif))
    plain = runs["no GIF"][0]
    print(
        f"10-block plan: {plain.blocks_correct}/{plain.blocks_total} correct, "
        f"{len(plain.events)} events; medians of {args.repeat} run(s)"
    )
    walls = {}
    for label, results in runs.items():
        wall = statistics.median(r.wall_seconds for r in results)
        render = statistics.median(r.render_seconds for r in results)
        sim = results[0].sim_seconds
        walls[label] = wall
        share = render / wall
        print(
            f"  {label:7s} wall {wall:6.2f} s  sim {sim:6.2f} s  "
            f"real-time factor {sim / wall:5.1f}x  rendering {100 * share:4.1f} %  "
            f"stepping/IK/control {100 * (1 - share):4.1f} %"
        )
    pairs = zip(runs["no GIF"], runs["GIF"], strict=True)
    ratios = [g.wall_seconds / p.wall_seconds for p, g in pairs]
    print(
        f"  GIF costs {statistics.median(ratios):.2f}x the wall time of no GIF "
        f"(runs: {', '.join(f'{r:.2f}' for r in ratios)})"
    )
    if args.trials <= 0:
        return
    timings: dict[int, list[float]] = {1: [], 2: []}
    for _ in range(args.repeat):
        for workers in (1, 2):
            start = time.perf_counter()
            result = run_trials(plan, blockset, n=args.trials, seed=0, workers=workers)
            timings[workers].append(time.perf_counter() - start)
            print(
                f"trials --n {args.trials} --workers {workers}: {timings[workers][-1]:6.2f} s  "
                f"blocks correct {result.blocks_correct_pct:.1f} %  "
                f"success {result.success_pct:.1f} %  ({_load()})",
                flush=True,
            )
    ratios = [one / two for one, two in zip(timings[1], timings[2], strict=True)]
    print(
        f"  throughput with 2 workers: {statistics.median(ratios):.2f}x median "
        f"(runs: {', '.join(f'{r:.2f}' for r in ratios)})"
    )
    print(f"after: {_load()}")


if __name__ == "__main__":
    main()
