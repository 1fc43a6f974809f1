"""Does a larger placement margin make robot builds under perception noise succeed more often?

For each Table II target (the offline Designer's plan with the target's block set), variants
of the design are made by moving the block of least placement margin along its worst
direction by a share of that margin (``--shifts``: 0 is the design itself, 1 all but 0.5 mm
of the margin), which lowers the plan's least placement margin with nothing else changed (the
blocks it carries move with it). Variants that statics finds out of equilibrium in build
order are left out. Each variant is built ``--trials`` times with Gaussian noise of
``--pose-noise-mm`` on every block pose the robot reads (``run_trials``, as ``idfra trials
--pose-noise-mm``); one table gives each variant's least placement margin, tilt margin and
successes, a second pools the successes by margin: below the noise or not.

    nice -n 10 .venv/bin/python benchmarks/margin_trials.py [--trials 5] [--pose-noise-mm 2]
        [--targets Giraffe House ...] [--shifts 0 1]
"""

from __future__ import annotations

import argparse
import math
import time

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import BlockSet, load_blockset
from idfra.check import check_plan
from idfra.experiment.spec import PAPER_FEASIBILITY_TARGETS, PAPER_TARGETS
from idfra.geometry import analyse, resolve_heights
from idfra.margins import placement_margins
from idfra.plan import AssemblyPlan
from idfra.sim.executor import BuildOptions
from idfra.sim.trials import run_trials
from idfra.statics import prefix_equilibria

BLOCKSETS = dict(PAPER_TARGETS)
LAST_SHIFT_SHORT_MM = 0.5  # a shift of the whole margin stops this short of it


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
    plan: AssemblyPlan, blockset: BlockSet, fractions: list[float]
) -> list[tuple[float, AssemblyPlan, float, float]]:
    """(shift, plan, least placement margin, tilt margin) of every variant that stands."""
    resolved = resolve_heights(plan)
    standing = [p.equilibrium for p in prefix_equilibria(resolved)]
    margins = placement_margins(resolved, standing)
    index = min(range(len(margins)), key=lambda i: margins[i].mm)
    worst = margins[index]
    if worst.direction_deg is None or worst.mm <= LAST_SHIFT_SHORT_MM:
        return []
    shifts = [min(f * worst.mm, worst.mm - LAST_SHIFT_SHORT_MM) for f in fractions]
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
    parser.add_argument("--trials", type=int, default=5)
    parser.add_argument("--workers", type=int, default=1)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--pose-noise-mm", type=float, default=2.0)
    parser.add_argument("--targets", nargs="+", default=list(PAPER_FEASIBILITY_TARGETS))
    parser.add_argument("--shifts", type=float, nargs="+", default=[0.0, 1.0])
    args = parser.parse_args()
    unknown = [t for t in args.targets if t not in BLOCKSETS]
    if unknown:
        parser.error(f"unknown targets {unknown}; the paper's are {sorted(BLOCKSETS)}")
    start, cpu = time.perf_counter(), time.process_time()
    designer = offline_agents().designer
    options = BuildOptions(pose_noise_mm=args.pose_noise_mm)
    noise = args.pose_noise_mm
    print(f"pose noise {noise:g} mm (sd), {args.trials} trials per design")
    print(
        "| target | moved mm | placement margin mm | tilt margin ° | successes "
        "| blocks correct | cpu s |"
    )
    print("|---|---|---|---|---|---|---|")
    pooled = {True: [0, 0], False: [0, 0]}  # margin below the noise: [successes, builds]
    for target in args.targets:
        blockset = load_blockset(BLOCKSETS[target])
        plan = designer.design(Context(target=target, blockset=blockset))
        for shift, candidate, margin, tilt in variants(plan, blockset, args.shifts):
            began = time.process_time()
            result = run_trials(
                candidate,
                blockset,
                n=args.trials,
                seed=args.seed,
                workers=args.workers,
                options=options,
            )
            wins = sum(t.success for t in result.per_trial)
            pooled[margin < noise][0] += wins
            pooled[margin < noise][1] += args.trials
            print(
                f"| {target} | {shift:.1f} | {margin:.1f} | {tilt:.1f} | {wins}/{args.trials} "
                f"| {result.blocks_correct_pct:.0f} % | {time.process_time() - began:.0f} |",
                flush=True,
            )
    print("\n| least placement margin | successes | share |\n|---|---|---|")
    for small, label in ((False, f">= {noise:g} mm (the noise)"), (True, f"< {noise:g} mm")):
        wins, builds = pooled[small]
        share = f"{100.0 * wins / builds:.0f} %" if builds else "-"
        print(f"| {label} | {wins}/{builds} | {share} |")
    print(f"\n{time.perf_counter() - start:.0f} s wall, {time.process_time() - cpu:.0f} s cpu")


if __name__ == "__main__":
    main()
