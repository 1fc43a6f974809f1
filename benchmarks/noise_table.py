"""Builds under perception noise, open- and closed-loop, on the six Table II targets.

For each target (the offline Designer's plan with the target's block set) and each noise
level, ``N`` builds (seeds ``seed .. seed + N - 1``) with Gaussian noise of that standard
deviation on every block position the robot reads (``idfra trials --pose-noise-mm``), once
with the paper's open-loop robot (``--open-loop``) and once closed-loop (the reads of each
block fused, each placed block read again, and re-gripped and placed again when seen off
its target). Prints successful builds out of N per cell, the corrections the closed-loop
builds made, and the events of every failed build.

With ``--cells DIR`` each cell's trials are written to ``DIR`` (one JSON file a cell) as
soon as the cell is done, and a cell already there is read back instead of run: a run
stopped part-way goes on where it stopped, and a table can be built up in chunks (one
level or one target at a time) and printed whole at the end.

    nice -n 10 .venv/bin/python benchmarks/noise_table.py [--trials 10] [--workers 2]
        [--levels 0 2 4 6] [--only giraffe house] [--cells /tmp/noise-cells]
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections import Counter
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.targets import TABLE_II, offline_designs

from idfra.sim.executor import BuildOptions
from idfra.sim.trials import TrialOutcome, run_trials

NOISE_MM = (0.0, 2.0, 4.0, 6.0)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--levels", type=float, nargs="+", default=list(NOISE_MM))
    parser.add_argument("--only", nargs="+", default=None, help="block set names to run")
    parser.add_argument("--modes", nargs="+", default=["open", "closed"])
    parser.add_argument("--cells", type=Path, default=None, help="keep each cell's trials here")
    args = parser.parse_args()
    start, cpu = time.perf_counter(), time.process_time()
    columns = [f"{mm:g} mm {mode}" for mm in args.levels for mode in args.modes]
    print(f"| target | blocks | {' | '.join(columns)} |\n|---|---|" + "---|" * len(columns))
    failures = []
    if args.cells is not None:
        args.cells.mkdir(parents=True, exist_ok=True)
    for target, setname, plan, blockset in offline_designs(TABLE_II, args.only):
        cells = []
        for mm in args.levels:
            for mode in args.modes:
                path = None
                if args.cells is not None:
                    name = f"{setname}_{mm:g}mm_{mode}_seed{args.seed}_n{args.trials}.json"
                    path = args.cells / name
                if path is not None and path.exists():
                    trials = [TrialOutcome(**t) for t in json.loads(path.read_text())["trials"]]
                else:
                    options = BuildOptions(pose_noise_mm=mm, open_loop=mode == "open")
                    trials = run_trials(
                        plan,
                        blockset,
                        n=args.trials,
                        seed=args.seed,
                        workers=args.workers,
                        options=options,
                    ).per_trial
                    if path is not None:
                        _write_cell(path, trials)
                wins = sum(t.success for t in trials)
                fixes = sum(t.events.count("correction") for t in trials)
                cells.append(f"{wins}/{args.trials}" + (f" ({fixes} fixes)" if fixes else ""))
                failures += [
                    f"{target}, {mm:g} mm {mode}, seed {t.seed}: {t.blocks_correct}/"
                    f"{t.blocks_total} blocks, events {_counts(t.events)}"
                    for t in trials
                    if not t.success
                ]
        print(f"| {target} | {len(plan.blocks)} | " + " | ".join(cells) + " |", flush=True)
    for line in failures:
        print(f"failed: {line}")
    # a pool's workers are not waited for one by one: their CPU is known with one worker only
    used = f", CPU {time.process_time() - cpu:.0f} s" if args.workers <= 1 else ""
    print(
        f"\nsuccessful builds of N (corrections made); wall {time.perf_counter() - start:.0f} s"
        f"{used}; load average " + " ".join(f"{v:.2f}" for v in os.getloadavg())
    )


def _write_cell(path: Path, trials: list[TrialOutcome]) -> None:
    """One cell's trials, written whole or not at all (a stopped run leaves no half cell)."""
    part = path.with_suffix(".part")
    part.write_text(json.dumps({"trials": [t.model_dump(mode="json") for t in trials]}))
    part.replace(path)


def _counts(events: list[str]) -> str:
    return ", ".join(f"{kind} {n}" for kind, n in Counter(events).items()) or "none"


if __name__ == "__main__":
    main()
