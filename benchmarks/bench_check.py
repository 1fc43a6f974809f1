"""Physics check speed: a 10-block and a 20-block plan, full check and prefix check.

Run: .venv/bin/python benchmarks/bench_check.py   (pin to one core: taskset -c 0 ...)
"""

from __future__ import annotations

import statistics
import time

from idfra.geometry import analyse, resolve_heights
from idfra.physics import check_stability, check_stable_in_order
from idfra.plan import AssemblyPlan, parse_plan


def towers(n_blocks: int) -> AssemblyPlan:
    """Stacks of two 25 mm cubes on a grid: n_blocks blocks, all resting."""
    blocks = []
    for i in range(n_blocks):
        column, level = divmod(i, 2)
        x = -90 + 36 * (column % 5)
        y = -60 + 40 * (column // 5)
        blocks.append(
            {
                "name": f"b{i}",
                "shape": "cuboid",
                "dimensions": {"x": 25, "y": 25, "z": 25},
                "position": {"x": x, "y": y, "z": 12.5 + 25 * level},
                "yaw": 0,
            }
        )
    return parse_plan(blocks, source="bench")


def timed(fn, repeats: int = 5) -> float:
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        samples.append(time.perf_counter() - start)
    return statistics.median(samples)


def main() -> None:
    print(f"{'plan':>10} {'geometry s':>11} {'stable s':>9} {'in order s':>11} {'total s':>8}")
    for n in (10, 20):
        plan = resolve_heights(towers(n))
        geometry = timed(lambda plan=plan: analyse(plan))
        stable = timed(lambda plan=plan: check_stability(plan))
        in_order = timed(lambda plan=plan: check_stable_in_order(plan))
        total = geometry + stable + in_order
        print(f"{n:>4} blocks {geometry:>11.4f} {stable:>9.3f} {in_order:>11.3f} {total:>8.3f}")


if __name__ == "__main__":
    main()
