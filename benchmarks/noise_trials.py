"""Feasibility under perception noise: Table II-style trials at 0, 1, 2 and 4 mm of noise.

For three of the paper's targets (the offline Designer's plan with the target's block set),
every block pose the robot reads gets Gaussian noise of the given standard deviation in x
and y (``BuildOptions.pose_noise_mm``); the table gives assemblies successful and blocks
correct over N trials per level, side by side.

    .venv/bin/python benchmarks/noise_trials.py [--trials 10] [--workers 2]
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.targets import TABLE_II, offline_designs

from idfra.sim.executor import BuildOptions
from idfra.sim.trials import run_trials

TARGETS = (TABLE_II[0], TABLE_II[1], ("bridge", "bridge"))
NOISE_MM = (0.0, 1.0, 2.0, 4.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--levels", type=float, nargs="+", default=list(NOISE_MM), help="noise levels (mm)"
    )
    args = parser.parse_args()
    start = time.perf_counter()
    header = " | ".join(f"{mm:g} mm" for mm in args.levels)
    print(f"| target | blocks | {header} |\n|---|---|" + "---|" * len(args.levels))
    for target, _, plan, blockset in offline_designs(TARGETS):
        cells = []
        for mm in args.levels:
            result = run_trials(
                plan,
                blockset,
                n=args.trials,
                seed=args.seed,
                workers=args.workers,
                options=BuildOptions(pose_noise_mm=mm),
            )
            wins = sum(t.success for t in result.per_trial)
            cells.append(f"{wins}/{args.trials} ({result.blocks_correct_pct:.0f} %)")
        print(f"| {target} | {len(plan.blocks)} | " + " | ".join(cells) + " |", flush=True)
    print(f"\nassemblies successful (blocks correct); {time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
