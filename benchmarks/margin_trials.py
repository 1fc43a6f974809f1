"""Does a larger placement margin make robot builds under perception noise succeed more often?

For each target (the offline Designer's plan with the target's block set), variants of the
design are made by moving the block of least placement margin along its worst direction by
0, 1/3, 2/3 and all but 0.5 mm of that margin, which lowers the plan's least placement margin
step by step with nothing else changed (the blocks it carries move with it). Variants that
statics finds out of equilibrium in build order are left out. Each variant is built
``--trials`` times with Gaussian noise of ``--pose-noise-mm`` on every block pose the robot
reads (as ``idfra trials --pose-noise-mm``); the table gives its least placement margin, tilt
margin and successes.

    nice -n 10 .venv/bin/python benchmarks/margin_trials.py [--trials 6] [--pose-noise-mm 2]
"""

from __future__ import annotations

import argparse
import math
import time

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import BlockSet, load_blockset
from idfra.check import check_plan
from idfra.geometry import analyse, resolve_heights
from idfra.margins import placement_margins
from idfra.plan import AssemblyPlan
from idfra.sim.executor import BuildOptions
from idfra.sim.trials import run_trials
from idfra.statics import prefix_equilibria

TARGETS = (("giraffe", "giraffe"), ("house", "house"), ("bridge", "bridge"))
SHIFT_FRACTIONS = (0.0, 1 / 3, 2 / 3)
LAST_SHIFT_SHORT_MM = 0.5  # the last variant stops this short of the margin


def _carried(plan: AssemblyPlan, index: int) -> set[int]:
    """``index`` and every block resting on it, directly or through others."""
    supports = [set(g.supports) for g in analyse(plan)]
    carried = {index}
    for i in range(index + 1, len(plan.blocks)):
        if supports[i] & carried:
            carried.add(i)
    return carried


def shifted(plan: AssemblyPlan, index: int, direction_deg: float, shift_mm: float) -> AssemblyPlan:
    """``plan`` with block ``index`` (and what it carries) moved ``shift_mm`` along a direction."""
    moving = _carried(plan, index)
    dx = shift_mm * math.cos(math.radians(direction_deg))
    dy = shift_mm * math.sin(math.radians(direction_deg))
    blocks = [
        b.model_copy(update={"position": b.position.model_copy(
            update={"x": b.position.x + dx, "y": b.position.y + dy})}) if i in moving else b
        for i, b in enumerate(plan.blocks)
    ]  # fmt: skip
    return plan.model_copy(update={"blocks": blocks})


def variants(
    plan: AssemblyPlan, blockset: BlockSet
) -> list[tuple[float, AssemblyPlan, float, float]]:
    """(shift, plan, least placement margin, tilt margin) of every variant that stands."""
    resolved = resolve_heights(plan)
    standing = [p.equilibrium for p in prefix_equilibria(resolved)]
    margins = placement_margins(resolved, standing)
    index = min(range(len(margins)), key=lambda i: margins[i].mm)
    worst = margins[index]
    if worst.direction_deg is None or worst.mm <= LAST_SHIFT_SHORT_MM:
        return []
    shifts = [f * worst.mm for f in SHIFT_FRACTIONS] + [worst.mm - LAST_SHIFT_SHORT_MM]
    out = []
    for shift in shifts:
        candidate = shifted(resolved, index, worst.direction_deg, shift)
        report = check_plan(candidate, blockset, stability="statics", margins=True).report
        if not report.equilibrium_in_order or report.placement_margin_mm is None:
            continue
        assert report.tilt_margin_deg is not None
        out.append((shift, candidate, report.placement_margin_mm, report.tilt_margin_deg))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=6)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--pose-noise-mm", type=float, default=2.0)
    parser.add_argument("--targets", nargs="+", default=[t for t, _ in TARGETS])
    args = parser.parse_args()
    start = time.perf_counter()
    designer = offline_agents().designer
    options = BuildOptions(pose_noise_mm=args.pose_noise_mm)
    print(f"pose noise {args.pose_noise_mm:g} mm (sd), {args.trials} trials per design")
    print(
        "| target | moved mm | placement margin mm | tilt margin ° | successes | blocks correct |"
    )
    print("|---|---|---|---|---|---|")
    for target, setname in TARGETS:
        if target not in args.targets:
            continue
        blockset = load_blockset(setname)
        plan = designer.design(Context(target=target, blockset=blockset))
        for shift, candidate, margin, tilt in variants(plan, blockset):
            result = run_trials(
                candidate,
                blockset,
                n=args.trials,
                seed=args.seed,
                workers=args.workers,
                options=options,
            )
            wins = sum(t.success for t in result.per_trial)
            print(
                f"| {target} | {shift:.1f} | {margin:.1f} | {tilt:.1f} | {wins}/{args.trials} "
                f"| {result.blocks_correct_pct:.0f} % |",
                flush=True,
            )
    print(f"\n{time.perf_counter() - start:.0f} s")


if __name__ == "__main__":
    main()
