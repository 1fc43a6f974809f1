"""Issue 5's acceptance table for the offline agents.

For each of the paper's 15 targets with its block set, and for a few targets the keyword
table does not list, the offline Designer's plan (what the offline loop keeps as its
final plan when nothing needs repair): blocks used, missing blocks, stable, stable in
build order, and — when the robot executor is installed — robot success over N trials.
Then the repair check: a defective plan (floating and overhanging blocks) through the
offline Judge and Replanner, with ``check_plan`` as the test, until it passes.

    .venv/bin/python benchmarks/offline_acceptance.py [--trials 10] [--workers 2] [--no-robot]
"""

from __future__ import annotations

import argparse
import time

from idfra.agents.base import Context, IterationRecord
from idfra.agents.offline import archetype_for, offline_agents
from idfra.blocks import PAPER_TARGETS, load_blockset
from idfra.check import check_plan
from idfra.plan import AssemblyPlan

UNSEEN_TARGETS = [
    ("lighthouse", "printed"),
    ("dragon", "mixed"),
    ("windmill", "house"),
    ("quokka", "giraffe"),
]


def defective_plan() -> AssemblyPlan:
    """A house whose roof floats 15 mm up and whose chimney hangs off the roof's edge."""

    def block(name: str, x: float, y: float, dims: tuple, z: float | None = None) -> dict:
        position = {"x": x, "y": y} | ({"z": z} if z is not None else {})
        return {
            "name": name,
            "shape": "cuboid",
            "dimensions": dict(zip("xyz", dims, strict=True)),
            "position": position,
            "yaw": 0,
        }

    corners = [(-1, -1), (1, -1), (-1, 1), (1, 1)]
    blocks = [
        block(f"wall {k + 1}", sx * 32.5, sy * 22.5, (25, 25, 50))
        for k, (sx, sy) in enumerate(corners)
    ]
    blocks += [block("roof", 0, 0, (90, 70, 20), z=75), block("chimney", 52, 0, (25, 25, 25))]
    return AssemblyPlan.model_validate({"target": "house", "blocks": blocks})


def repair_iterations(max_iterations: int = 3) -> int | None:
    """Iterations of the offline loop (check only) until the defective plan passes."""
    agents = offline_agents()
    blockset = load_blockset("house")
    ctx = Context(target="house", blockset=blockset)
    plan = defective_plan()
    history: list[IterationRecord] = []
    for index in range(max_iterations + 1):
        report = check_plan(plan, blockset).report
        if report.ok and report.stable_in_order:
            return index
        record = IterationRecord(index=index, plan=plan, check=report, build=None)
        record.feedback = agents.judge.judge(ctx, record)
        history.append(record)
        plan = agents.replanner.replan(ctx, history)
    return None


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--no-robot", action="store_true")
    args = parser.parse_args()
    run_trials = None
    if not args.no_robot:
        try:
            from idfra.sim.trials import run_trials
        except ImportError:
            run_trials = None
    designer = offline_agents().designer
    header = (
        f"{'target':18} {'set':13} {'archetype':10} {'blocks':>6} {'missing':>7} "
        f"{'stable':>6} {'in order':>8} {'robot':>7} {'design s':>8}"
    )
    print(header)
    print("-" * len(header))
    for group, targets in (("paper", PAPER_TARGETS), ("unseen", UNSEEN_TARGETS)):
        if group == "unseen":
            print("-- targets the keyword table does not list, or lists for another set --")
        for target, set_name in targets:
            blockset = load_blockset(set_name)
            start = time.perf_counter()
            plan = designer.design(Context(target=target, blockset=blockset))
            took = time.perf_counter() - start
            report = check_plan(plan, blockset).report
            robot = "-"
            if run_trials is not None:
                result = run_trials(plan, blockset, n=args.trials, workers=args.workers)
                wins = sum(t.success for t in result.per_trial)
                robot = f"{wins}/{args.trials}"
            print(
                f"{target:18} {set_name:13} {archetype_for(target):10} "
                f"{len(plan.blocks):>3}/{blockset.total_blocks:<2} "
                f"{len(report.missing_blocks):>7} {report.stable!s:>6} "
                f"{report.stable_in_order!s:>8} {robot:>7} {took:>8.2f}",
                flush=True,
            )
    fixed = repair_iterations()
    print()
    print(
        "defective plan (floating roof, overhanging chimney) repaired after "
        + (f"{fixed} iteration(s)" if fixed is not None else "more than 3 iterations: FAIL")
    )


if __name__ == "__main__":
    main()
