"""Speed of a robot build: a 10-block plan with and without the GIF, and trials on 1 vs 2 workers.

Prints wall time, simulated time, real-time factor, and the share of wall time spent rendering
(the rest is physics stepping, IK and control). Targets (issue 3, one core): ≥ 10× real time
without the GIF, the GIF costing at most 2× wall, ≥ 1.7× trial throughput with 2 workers.

    .venv/bin/python benchmarks/bench_execute.py [--trials 10]
"""

from __future__ import annotations

import argparse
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


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    args = parser.parse_args()
    plan = parse_plan(TEN_BLOCKS, source="bench")
    blockset = load_blockset("house")
    with tempfile.TemporaryDirectory() as tmp:
        plain = execute_plan(plan, blockset, seed=0, out_dir=Path(tmp) / "plain", gif=False)
        gif = execute_plan(plan, blockset, seed=0, out_dir=Path(tmp) / "gif", gif=True)
    print(
        f"10-block plan: {plain.blocks_correct}/{plain.blocks_total} correct, "
        f"{len(plain.events)} events"
    )
    for label, r in (("no GIF", plain), ("GIF", gif)):
        rtf = r.sim_seconds / r.wall_seconds
        share = r.render_seconds / r.wall_seconds
        print(
            f"  {label:7s} wall {r.wall_seconds:6.2f} s  sim {r.sim_seconds:6.2f} s  "
            f"real-time factor {rtf:5.1f}x  rendering {100 * share:4.1f} %  "
            f"stepping/IK/control {100 * (1 - share):4.1f} %"
        )
    print(f"  GIF costs {gif.wall_seconds / plain.wall_seconds:.2f}x the wall time of no GIF")
    timings = {}
    for workers in (1, 2):
        start = time.perf_counter()
        result = run_trials(plan, blockset, n=args.trials, seed=0, workers=workers)
        timings[workers] = time.perf_counter() - start
        print(
            f"trials --n {args.trials} --workers {workers}: {timings[workers]:6.2f} s  "
            f"blocks correct {result.blocks_correct_pct:.1f} %  success {result.success_pct:.1f} %"
        )
    print(f"  throughput with 2 workers: {timings[1] / timings[2]:.2f}x")


if __name__ == "__main__":
    main()
