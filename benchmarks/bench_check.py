"""Physics check speed: ``check_plan`` (``both``) against Blox-Net's check on plans of 3 to
20 blocks, side by side in one process, with their verdicts.

Blox-Net's check (reference §2.3): every prefix of the build order in a reset world, 500
steps at 1/240 s, no early stop; it ends at the first prefix whose newest block left its
place ("falls at"). ``baseline`` is idfra's port of it (``idfra.baseline.first_unstable``:
prefixes in one world, each settled with the drift rule and stopped early). ``check_plan``
with ``both`` proves stacks in closed form (standing or tipping; else solves the statics LP
of the prefix), simulates the whole plan (briefly when statics proved it far from tipping:
``idfra.proven``) and simulates only the prefixes statics could neither prove nor show to
tip by more than ``PROVEN_MARGIN_MM``; a fall it lets finish is stepped on with the coarser
``FALL_FINISH`` solver once a block has left tolerance, and ends once it has come to rest.
``verdict`` is ``check_plan(..., settle_falls=False)``: the same verdicts, with the
simulation of a plan that falls stopped at the first block that leaves tolerance (``check``
lets the fall finish, so its displacements say where the blocks came to rest). Both sides
use the same contact model (``PhysicsParams``).

Three families per size, each checked to be what it says ("family" column):
``stands`` (towers of two cubes: every prefix and the whole plan rest), ``falls`` (the last
cube placed on another moved 17 mm out to where nothing is: the whole plan falls) and
``prefix falls`` (a cube moved 17 mm out that the last cube, placed after it, holds up as a
bridge: a prefix falls, the whole plan stands).

Times are CPU seconds of this process (medians; the four checks run in turn within every
repeat), so other load on a shared machine weighs on all of them alike.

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
from idfra.check import CheckReport, check_plan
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


CUBE_MM = 25.0
OUT_MM = 17.0  # a cube moved this far out has its centre 4.5 mm past its support's edge


def _cube(name: str, column: int, level: int, dx: float = 0.0, dy: float = 0.0) -> dict:
    """A 25 mm cube at ``level`` of grid column ``column`` (5 columns a row, 36 mm apart;
    rows 40 mm apart), moved ``dx``, ``dy`` mm."""
    x = -90 + 36 * (column % 5) + dx
    y = -60 + 40 * (column // 5) + dy
    dimensions = {"x": CUBE_MM, "y": CUBE_MM, "z": CUBE_MM}
    position = {"x": x, "y": y, "z": CUBE_MM / 2 + CUBE_MM * level}
    return {"name": name, "shape": "cuboid", "dimensions": dimensions, "position": position}


def _grid(n_blocks: int) -> list[dict]:
    """Stacks of two cubes, column by column: n_blocks blocks, every prefix resting."""
    return [_cube(f"b{i}", *divmod(i, 2)) for i in range(n_blocks)]


def towers(n_blocks: int) -> AssemblyPlan:
    """Stands: every prefix and the whole plan rest."""
    return parse_plan(_grid(n_blocks), source="bench")


def toppled(n_blocks: int) -> AssemblyPlan:
    """Falls: the last cube placed on another moved OUT_MM sideways (+y) to where nothing is
    beside or below it, so it tips off in every prefix that holds it and in the whole plan."""
    blocks = _grid(n_blocks)
    top = max(i for i, b in enumerate(blocks) if b["position"]["z"] > CUBE_MM)
    blocks[top]["position"]["y"] += OUT_MM
    return parse_plan(blocks, source="bench")


def bridged(n_blocks: int) -> AssemblyPlan:
    """A prefix falls, the whole plan stands: towers of n_blocks - 3 blocks, then a cube, a
    cube on it moved OUT_MM towards the next column (+x), and last the cube of that column
    that the moved one comes to rest on as well. Before that last cube is placed, the moved
    one tips off; once it is placed, the moved one bridges the two."""
    blocks = _grid(n_blocks - 3)
    column = (n_blocks - 3 + 1) // 2  # the first empty column
    if column % 5 == 4:  # the last of its row: the bridge needs a column beside it
        column += 1
    blocks.append(_cube(f"b{n_blocks - 3}", column, 0))
    blocks.append(_cube(f"b{n_blocks - 2}", column, 1, dx=OUT_MM))
    blocks.append(_cube(f"b{n_blocks - 1}", column + 1, 0))
    return parse_plan(blocks, source="bench")


FAMILIES = {"stands": towers, "falls": toppled, "prefix falls": bridged}


def timed(fn, repeats: int = 5) -> float:
    """Median CPU seconds of this process (robust to other load on a shared machine)."""
    return side_by_side({"fn": fn}, repeats)["fn"]


def side_by_side(fns: dict, repeats: int) -> dict:
    """Median CPU seconds of this process per function, the functions run in turn within
    every repeat (so a change of load over the run weighs on all of them alike)."""
    samples: dict = {name: [] for name in fns}
    for _ in range(repeats):
        for name, fn in fns.items():
            start = time.process_time()
            fn()
            samples[name].append(time.process_time() - start)
    return {name: statistics.median(s) for name, s in samples.items()}


def bloxnet_check(plan: AssemblyPlan) -> int | None:
    """Blox-Net: each prefix in a reset world, 500 steps at 1/240 s, the newest block judged;
    the first prefix (its number of blocks) whose newest block left its place, or None."""
    params = replace(PHYSICS, dt=BLOXNET_DT)
    for k in range(len(plan.blocks)):
        with StabilityWorld(params, tolerance=PLACE_TOLERANCE) as world:
            for block in plan.blocks[: k + 1]:
                world.add(block)
            for _ in range(BLOXNET_STEPS):
                world.client.stepSimulation()
            if not world.drifts()[k].within(PLACE_TOLERANCE):
                return k + 1
    return None


def family_holds(kind: str, report: CheckReport) -> bool:
    """The plan is what its family says: all stands; the whole plan falls; only a prefix."""
    whole = bool(report.stable and report.equilibrium)
    every_prefix = bool(report.stable_in_order and report.equilibrium_in_order)
    if kind == "stands":
        return whole and every_prefix
    if kind == "falls":
        return report.stable is False and report.equilibrium is False
    return whole and report.stable_in_order is False and report.equilibrium_in_order is False


def versus_bloxnet(sizes: tuple[int, ...], repeats: int) -> None:
    """``check_plan`` (both) against Blox-Net's check, per plan size and family; times are
    medians, verdicts must agree, and each plan must be what its family says."""
    printed = load_blockset("printed")
    print(
        f"{'blocks':>6} {'plan':>12} {'falls at':>8} {'bloxnet s':>10} {'baseline s':>11} "
        f"{'check s':>8} {'verdict s':>10} {'check vs bloxnet':>17} {'verdict vs bloxnet':>19} "
        f"{'vs baseline':>12} {'verdicts':>9} {'family':>7}"
    )
    ratios = []
    verdict_ratios = []
    for n in sizes:
        for kind, family in FAMILIES.items():
            plan = resolve_heights(family(n))
            ours = check_plan(plan, printed, stability="both").report
            quick = check_plan(plan, printed, stability="both", settle_falls=False).report
            verdict = bool(ours.stable and ours.stable_in_order and ours.equilibrium)
            falls_at = bloxnet_check(plan)
            same = verdict == (falls_at is None) == (first_unstable(plan) is None)
            fields = ("ok", "stable", "stable_in_order", "equilibrium", "equilibrium_in_order")
            same = same and all(getattr(ours, f) == getattr(quick, f) for f in fields)
            times = side_by_side(
                {
                    "bloxnet": lambda plan=plan: bloxnet_check(plan),
                    "baseline": lambda plan=plan: first_unstable(plan),
                    "check": lambda plan=plan: check_plan(plan, printed, stability="both"),
                    "verdict": lambda plan=plan: check_plan(
                        plan, printed, stability="both", settle_falls=False
                    ),
                },
                repeats,
            )
            blox, base, check, fast = (
                times[k] for k in ("bloxnet", "baseline", "check", "verdict")
            )
            ratios.append(blox / check)
            verdict_ratios.append(blox / fast)
            print(
                f"{n:>6} {kind:>12} {falls_at or '-':>8} {blox:>10.4f} {base:>11.4f} "
                f"{check:>8.4f} {fast:>10.4f} {blox / check:>16.1f}x {blox / fast:>18.1f}x "
                f"{base / fast:>11.1f}x {'same' if same else 'DIFFER':>9} "
                f"{'yes' if family_holds(kind, ours) else 'NO':>7}"
            )
    print(
        f"speed-up against Blox-Net's check: check median {statistics.median(ratios):.1f}x, "
        f"least {min(ratios):.1f}x; verdict median {statistics.median(verdict_ratios):.1f}x, "
        f"least {min(verdict_ratios):.1f}x"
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
