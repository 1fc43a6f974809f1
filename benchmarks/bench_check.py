"""Physics check speed: a 10-block and a 20-block plan, full check and prefix check, and
``check_plan`` against the paper's baseline on the same plans, side by side in one run.

The baseline is Blox-Net's check (reference §2.3): every prefix of the build order in a
fresh world, 500 steps at 1/240 s, no early stop. ``check_plan`` with ``both`` solves the
statics of every prefix, simulates the whole plan, and simulates only the prefixes statics
could not prove.

Times are CPU seconds of this process (medians), so other load on a shared machine does
not distort the ratios.

Run: .venv/bin/python benchmarks/bench_check.py   (pin to one core: taskset -c 0 ...)
"""

from __future__ import annotations

import statistics
import time
from dataclasses import replace

from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.config import PHYSICS
from idfra.geometry import analyse, resolve_heights
from idfra.physics import StabilityWorld, check_stability, check_stable_in_order
from idfra.plan import AssemblyPlan, parse_plan
from idfra.statics import prefix_equilibria

BLOXNET_DT = 1.0 / 240.0
BLOXNET_STEPS = 500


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
    """Median CPU seconds of this process (robust to other load on a shared machine)."""
    samples = []
    for _ in range(repeats):
        start = time.process_time()
        fn()
        samples.append(time.process_time() - start)
    return statistics.median(samples)


def bloxnet_check(plan: AssemblyPlan) -> bool:
    """Blox-Net: each prefix in a fresh world, 500 steps at 1/240 s, the newest block judged."""
    params = replace(PHYSICS, dt=BLOXNET_DT)
    for k in range(len(plan.blocks)):
        with StabilityWorld(params) as world:
            for block in plan.blocks[: k + 1]:
                world.add(block)
            for _ in range(BLOXNET_STEPS):
                world.client.stepSimulation()
            if not world.drifts()[k].stayed:
                return False
    return True


def main() -> None:
    print(f"{'plan':>10} {'geometry s':>11} {'stable s':>9} {'in order s':>11} {'total s':>8}")
    for n in (10, 20):
        plan = resolve_heights(towers(n))
        geometry = timed(lambda plan=plan: analyse(plan))
        stable = timed(lambda plan=plan: check_stability(plan))
        in_order = timed(lambda plan=plan: check_stable_in_order(plan))
        total = geometry + stable + in_order
        print(f"{n:>4} blocks {geometry:>11.4f} {stable:>9.3f} {in_order:>11.3f} {total:>8.3f}")
    printed = load_blockset("printed")
    print()
    print(
        f"{'plan':>10} {'bloxnet s':>10} {'statics s':>10} {'check sim s':>12} "
        f"{'check both s':>13} {'sim speedup':>12} {'both speedup':>13}"
    )
    for n in (10, 20):
        plan = resolve_heights(towers(n))
        assert check_plan(plan, printed, stability="both").report.stable_in_order
        baseline = timed(lambda plan=plan: bloxnet_check(plan), repeats=3)
        statics = timed(lambda plan=plan: prefix_equilibria(plan))
        sim = timed(lambda plan=plan: check_plan(plan, printed, stability="sim"))
        both = timed(lambda plan=plan: check_plan(plan, printed, stability="both"))
        print(
            f"{n:>4} blocks {baseline:>10.3f} {statics:>10.3f} {sim:>12.3f} {both:>13.3f} "
            f"{baseline / sim:>11.1f}x {baseline / both:>12.1f}x"
        )


if __name__ == "__main__":
    main()
