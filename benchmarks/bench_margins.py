"""What the stability margins cost per plan, beside one equilibrium check.

For staggered towers of 2-20 cubes and the offline Designer's plans of three targets, the
median wall time of: one whole-plan equilibrium LP (``check_equilibrium``), every prefix's
(``prefix_equilibria``), the tilt margins of every prefix, the placement margins of every
block, and the joints that open (one LP).

    nice -n 10 .venv/bin/python benchmarks/bench_margins.py [--repeats 3]
"""

from __future__ import annotations

import argparse
import statistics
import time
from collections.abc import Callable

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import load_blockset
from idfra.geometry import resolve_heights
from idfra.joints import analyse_joints
from idfra.margins import placement_margins, tilt_margins
from idfra.plan import AssemblyPlan, parse_plan
from idfra.statics import check_equilibrium, plan_contacts, prefix_equilibria


def _tower(levels: int) -> AssemblyPlan:
    blocks = [
        {
            "shape": "cuboid",
            "dimensions": {"x": 25, "y": 25, "z": 25},
            "position": {"x": 2.0 * (k % 3), "y": 1.5 * (k % 2)},
            "yaw": 0,
        }
        for k in range(levels)
    ]
    return resolve_heights(parse_plan(blocks, source=f"{levels}-tower"))


def _median_ms(run: Callable[[], object], repeats: int) -> float:
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        run()
        times.append(time.perf_counter() - start)
    return 1e3 * statistics.median(times)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args()
    plans = [(f"tower of {n}", _tower(n)) for n in (2, 5, 10, 20)]
    designer = offline_agents().designer
    for target in ("giraffe", "house", "bridge"):
        plan = designer.design(Context(target=target, blockset=load_blockset(target)))
        plans.append((target, resolve_heights(plan)))
    print("| plan | blocks | equilibrium ms | every prefix ms | tilt margins ms "
          "| placement margins ms | joints ms |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for name, plan in plans:
        standing = [p.equilibrium for p in prefix_equilibria(plan)]
        cells = [
            _median_ms(lambda p=plan: check_equilibrium(p), args.repeats),
            _median_ms(lambda p=plan: prefix_equilibria(p), args.repeats),
            _median_ms(lambda p=plan, s=standing: tilt_margins(p, s), args.repeats),
            _median_ms(lambda p=plan, s=standing: placement_margins(p, s), args.repeats),
            _median_ms(lambda p=plan: analyse_joints(*plan_contacts(p)), args.repeats),
        ]
        row = " | ".join(f"{c:.0f}" for c in cells)
        print(f"| {name} | {len(plan.blocks)} | {row} |", flush=True)


if __name__ == "__main__":
    main()
