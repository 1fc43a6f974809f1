"""Every field ``idfra check --json`` reports, for a corpus of plans: compare two source trees.

A speed-up of the check must leave its report as it was. This writes the report of
``check_plan`` (``CheckReport``, as JSON) for each plan of a seeded corpus, one line each:
``bench_check.py``'s three families at 3 to 20 blocks, ``statics_vs_sim.py``'s near-boundary
families, and the plans of ``tests/test_check_fast_path.py``; each with ``settle_falls`` on
and off, and for the smaller plans also with margins, ``sim`` alone and ``statics`` alone.
Run it on each tree and compare the files byte for byte:

    PYTHONPATH=<tree A>/src .venv/bin/python benchmarks/check_fields.py > a.jsonl
    PYTHONPATH=<tree B>/src .venv/bin/python benchmarks/check_fields.py > b.jsonl
    cmp a.jsonl b.jsonl

Run from the repository root: [--seed 0] [--per-family 6]
"""

from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path[:0] = [str(ROOT / "benchmarks"), str(ROOT)]

from tests.test_check_fast_path import PLANS  # noqa: E402

import bench_check  # noqa: E402
import statics_vs_sim  # noqa: E402
from idfra.blocks import load_blockset  # noqa: E402
from idfra.check import check_plan  # noqa: E402
from idfra.plan import AssemblyPlan, parse_plan  # noqa: E402

SIZES = (3, 4, 5, 9, 12, 20)
SMALL = 5  # plans up to this many blocks are also checked with margins and each way alone


def corpus(seed: int, per_family: int) -> list[tuple[str, AssemblyPlan]]:
    plans = [
        (f"bench {n} {kind}", family(n))
        for n in SIZES
        for kind, family in bench_check.FAMILIES.items()
    ]
    rng = np.random.default_rng(seed)
    for name, family in statics_vs_sim.FAMILIES.items():
        for k in range(per_family):
            blocks, _ = family(rng)
            plans.append((f"{name} {k}", parse_plan(blocks, source=name)))
    plans.extend(PLANS.items())
    return plans


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--per-family", type=int, default=6)
    args = parser.parse_args()
    printed = load_blockset("printed")
    for name, plan in corpus(args.seed, args.per_family):
        runs: list[tuple[dict[str, object], dict[str, object]]] = [
            ({"settle_falls": settle}, {"stability": "both", "settle_falls": settle})
            for settle in (True, False)
        ]
        if len(plan.blocks) <= SMALL:
            runs.append(({"margins": True}, {"stability": "both", "margins": True}))
            runs.extend(({"mode": mode}, {"stability": mode}) for mode in ("sim", "statics"))
        for label, options in runs:
            report = check_plan(plan, printed, **options).report  # type: ignore[arg-type]
            line = {"plan": name, **label, "report": report.json_object()}
            print(json.dumps(line, sort_keys=True))


if __name__ == "__main__":
    main()
