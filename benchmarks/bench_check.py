"""Physics check speed: ``check_plan`` (``both``) against Blox-Net's check on plans of 3 to
20 blocks, side by side in one process, with their verdicts.

Blox-Net's check (reference §2.3): every prefix of the build order in a reset world, 500
steps at 1/240 s, no early stop. ``baseline`` is idfra's port of it
(``idfra.baseline.first_unstable``: prefixes in one world, each settled with the drift rule
and stopped early). ``check_plan`` with ``both`` proves stacks in closed form (else solves
the statics LP of every prefix), simulates the whole plan (briefly when statics proved every
prefix far from tipping) and simulates only the prefixes statics could not prove. ``verdict``
is ``check_plan(..., settle_falls=False)``: the same verdicts, with the simulation of a plan
that falls stopped at the first block that leaves tolerance (``check`` lets the fall finish,
so its displacements say where the blocks came to rest). Both sides use the same contact
model (``PhysicsParams``).

Times are CPU seconds of this process (medians), so other load on a shared machine does
not distort the ratios.

Run: .venv/bin/python benchmarks/bench_check.py [--sizes 3 5 9 12 20] [--repeats 5] [--parts]
(pin to one core: taskset -c 0 ...)
"""

from __future__ import annotations

import argparse
import statistics
import time
from dataclasses import replace

from idfra.baseline import first_unstable
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.config import PHYSICS
from idfra.geometry import analyse, resolve_heights
from idfra.physics import (
    PLACE_TOLERANCE,
    StabilityWorld,
    check_stability,
    check_stable_in_order,
)
from idfra.plan import AssemblyPlan, parse_plan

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
    """Blox-Net: each prefix in a reset world, 500 steps at 1/240 s, the newest block judged."""
    params = replace(PHYSICS, dt=BLOXNET_DT)
    for k in range(len(plan.blocks)):
        with StabilityWorld(params, tolerance=PLACE_TOLERANCE) as world:
            for block in plan.blocks[: k + 1]:
                world.add(block)
            for _ in range(BLOXNET_STEPS):
                world.client.stepSimulation()
            if not world.drifts()[k].within(PLACE_TOLERANCE):
                return False
    return True


def with_fall(plan: AssemblyPlan) -> AssemblyPlan:
    """The same plan with its last stacked block moved 17 mm out: past its support's edge."""
    blocks = [b.model_dump(mode="json") for b in plan.blocks]
    top = max(i for i, b in enumerate(blocks) if b["position"]["z"] > 20.0)
    blocks[top]["position"]["x"] += 17.0
    return resolve_heights(parse_plan(blocks, source="bench"))


def versus_bloxnet(sizes: tuple[int, ...], repeats: int) -> None:
    """``check_plan`` (both) against Blox-Net's check, per plan size: a standing plan and
    the same plan with a falling top block; times are medians, verdicts must agree."""
    printed = load_blockset("printed")
    print(
        f"{'blocks':>6} {'plan':>8} {'bloxnet s':>10} {'baseline s':>11} {'check s':>8} "
        f"{'verdict s':>10} {'check vs bloxnet':>17} {'verdict vs bloxnet':>19} "
        f"{'vs baseline':>12} {'verdicts':>9}"
    )
    ratios = []
    verdict_ratios = []
    for n in sizes:
        standing = resolve_heights(towers(n))
        for kind, plan in (("stands", standing), ("falls", with_fall(standing))):
            ours = check_plan(plan, printed, stability="both").report
            quick = check_plan(plan, printed, stability="both", settle_falls=False).report
            verdict = bool(ours.stable and ours.stable_in_order and ours.equilibrium)
            same = verdict == bloxnet_check(plan) == (first_unstable(plan) is None)
            fields = ("ok", "stable", "stable_in_order", "equilibrium", "equilibrium_in_order")
            same = same and all(getattr(ours, f) == getattr(quick, f) for f in fields)
            blox = timed(lambda plan=plan: bloxnet_check(plan), repeats=repeats)
            base = timed(lambda plan=plan: first_unstable(plan), repeats=repeats)
            check = timed(lambda plan=plan: check_plan(plan, printed, stability="both"), repeats)
            fast = timed(
                lambda plan=plan: check_plan(plan, printed, stability="both", settle_falls=False),
                repeats,
            )
            ratios.append(blox / check)
            verdict_ratios.append(blox / fast)
            print(
                f"{n:>6} {kind:>8} {blox:>10.4f} {base:>11.4f} {check:>8.4f} {fast:>10.4f} "
                f"{blox / check:>16.1f}x {blox / fast:>18.1f}x {base / fast:>11.1f}x "
                f"{'same' if same else 'DIFFER':>9}"
            )
    print(
        f"median speed-up against Blox-Net's check: check {statistics.median(ratios):.1f}x, "
        f"verdict {statistics.median(verdict_ratios):.1f}x"
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[3, 5, 9, 12, 20])
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--parts", action="store_true", help="also time the check's parts")
    args = parser.parse_args()
    if args.parts:
        print(f"{'plan':>10} {'geometry s':>11} {'stable s':>9} {'in order s':>11} {'total s':>8}")
        for n in (10, 20):
            plan = resolve_heights(towers(n))
            geometry = timed(lambda plan=plan: analyse(plan))
            stable = timed(lambda plan=plan: check_stability(plan))
            in_order = timed(lambda plan=plan: check_stable_in_order(plan))
            total = geometry + stable + in_order
            print(f"{n:>4} blocks {geometry:>11.4f} {stable:>9.3f} {in_order:>11.3f} {total:>8.3f}")
        print()
    versus_bloxnet(tuple(args.sizes), args.repeats)


if __name__ == "__main__":
    main()
