"""Robot acceptance table: trials success of the simulated UR5e over many plans.

Plans: the bundled example (``examples/giraffe_plan.json`` with the giraffe set), the offline
Designer's plan for each of the paper's 15 targets with its block set, and a few plans of our
own with dimension switches, cylinders and odd yaws (45°, −30°). For each: blocks, success
over N trials, % blocks correct, and the events of the failed trials (each failed seed is
built again, alone, to read its events: builds are deterministic per seed).

    .venv/bin/python benchmarks/robot_acceptance.py [--trials 10] [--workers 2] [--only NAME]
"""

from __future__ import annotations

import argparse
import collections
import json
import time
from pathlib import Path

from idfra.agents.base import Context
from idfra.agents.offline import offline_agents
from idfra.blocks import PAPER_TARGETS, load_blockset
from idfra.plan import AssemblyPlan, parse_plan
from idfra.sim.executor import execute_plan
from idfra.sim.trials import run_trials

ROOT = Path(__file__).resolve().parents[1]


def _box(x, y, z, px, py, yaw=0.0, pz=None):
    position = {"x": px, "y": py} | ({} if pz is None else {"z": pz})
    return {
        "shape": "cuboid",
        "dimensions": {"x": x, "y": y, "z": z},
        "position": position,
        "yaw": yaw,
    }


def _cyl(r, h, px, py, pz=None):
    position = {"x": px, "y": py} | ({} if pz is None else {"z": pz})
    return {
        "shape": "cylinder",
        "dimensions": {"radius": r, "height": h},
        "position": position,
        "yaw": 0,
    }


# Our own plans on the `printed` set (25³ ×4, 25×25×50 ×5, 100×25×25 ×4, cylinders r20 h40 ×4,
# 90×70×20 ×2, cylinders r40 h10 ×2): every neighbour at least 5 mm apart.
OWN_PLANS = {
    "odd-yaws": [
        _box(25, 25, 50, -60, -60, yaw=45),
        _box(25, 25, 50, 60, -60, yaw=-30),
        _box(100, 25, 25, 0, 40, yaw=45),
        _box(50, 25, 25, 0, -60, yaw=-30),  # a post laid down
        _box(25, 25, 25, 70, 60, yaw=-30),
        _cyl(20, 40, -70, 60),
    ],
    "switches": [
        _box(25, 50, 25, -60, 0),  # laid down along y
        _box(50, 25, 25, 0, -70, yaw=90),  # laid down, turned
        _box(25, 100, 25, 60, 0, yaw=-30),  # a bar along y
        _box(25, 25, 100, -60, 70),  # a bar stood up
        _box(90, 20, 70, 20, 80),  # a slab on its long edge
        _box(25, 25, 25, -60, 0, yaw=45),  # on the laid-down post
    ],
    "cylinders": [
        _cyl(40, 10, -50, -40),
        _cyl(20, 40, -50, -40),  # on the disc
        _box(25, 25, 25, -50, -40, yaw=-30),  # on the cylinder
        _box(90, 70, 20, 50, 30),
        _cyl(40, 10, 50, 30),  # a disc on the slab
        _cyl(20, 40, 50, 30),
        _cyl(20, 40, -60, 60),
    ],
    "yawed-bridge": [
        _box(25, 25, 50, 28.28, 28.28, yaw=45),
        _box(25, 25, 50, -28.28, -28.28, yaw=45),
        _box(100, 25, 25, 0, 0, yaw=45),  # spans both posts
        _box(25, 25, 25, 0, 0, yaw=-30),
        _box(50, 25, 25, 60, -60, yaw=-30),  # a post laid down
        _cyl(20, 40, -60, 60),
    ],
    "table": [
        _box(25, 25, 50, 32.5, 22.5),
        _box(25, 25, 50, 32.5, -22.5),
        _box(25, 25, 50, -32.5, 22.5),
        _box(25, 25, 50, -32.5, -22.5),
        _box(90, 70, 20, 0, 0),
        _cyl(40, 10, 0, 0),
        _cyl(20, 40, 0, 0),
        _box(100, 25, 25, 0, -75, yaw=-30),
        _box(25, 25, 50, 0, 80),
    ],
}


def plans() -> list[tuple[str, str, AssemblyPlan]]:
    out: list[tuple[str, str, AssemblyPlan]] = []
    example = json.loads((ROOT / "examples" / "giraffe_plan.json").read_text())
    out.append(("example giraffe", "giraffe", parse_plan(example, source="example")))
    designer = offline_agents().designer
    for target, setname in PAPER_TARGETS:
        plan = designer.design(Context(target=target, blockset=load_blockset(setname)))
        out.append((target, setname, plan))
    for name, blocks in OWN_PLANS.items():
        out.append((f"own: {name}", "printed", parse_plan(blocks, source=name)))
    return out


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--trials", type=int, default=10)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--only", default=None, help="rows whose name contains this")
    parser.add_argument("--save", type=Path, default=None, help="write the plans here")
    args = parser.parse_args()
    rows = []
    start = time.perf_counter()
    print(
        f"| target | set | blocks | success /{args.trials} | blocks correct | robot s "
        "| peak joint rad/s | peak TCP m/s | failure events |"
        "\n|---|---|---|---|---|---|---|---|---|"
    )
    for name, setname, plan in plans():
        if args.only and args.only.lower() not in name.lower():
            continue
        if args.save:
            args.save.mkdir(parents=True, exist_ok=True)
            path = args.save / f"{name.replace(' ', '_').replace(':', '')}.json"
            path.write_text(json.dumps(plan.model_dump(mode="json"), indent=1))
        blockset = load_blockset(setname)
        result = run_trials(plan, blockset, n=args.trials, seed=args.seed, workers=args.workers)
        events: collections.Counter[str] = collections.Counter()
        for trial in result.per_trial:
            if trial.success:
                continue
            again = execute_plan(plan, blockset, seed=trial.seed, record=False)
            kinds = {e.type for e in again.events} or {"misplaced (no event)"}
            if again.missing_blocks:
                kinds.add("missing blocks")
            for kind in kinds:
                events[kind] += 1
            details = "; ".join(f"b{e.block} {e.type}: {e.detail}" for e in again.events[:3])
            print(f"    seed {trial.seed}: {details or 'no events'}", flush=True)
        wins = sum(t.success for t in result.per_trial)
        text = ", ".join(f"{k} ×{v}" for k, v in events.most_common()) or "—"
        trials = result.per_trial
        robot_s = sum(t.robot_seconds for t in trials) / len(trials)
        peak_q = max(t.peak_joint_speed_rad_s for t in trials)
        peak_tcp = max(t.peak_tcp_speed_m_s for t in trials)
        print(
            f"| {name} | {setname} | {len(plan.blocks)} | {wins}/{args.trials} "
            f"| {result.blocks_correct_pct:.1f} % | {robot_s:.1f} | {peak_q:.2f} | {peak_tcp:.3f} "
            f"| {text} |",
            flush=True,
        )
        rows.append((name, wins))
    passed = sum(w >= 0.9 * args.trials for _, w in rows)
    print(
        f"\n{passed}/{len(rows)} plans at ≥ 90 % success; {time.perf_counter() - start:.0f} s",
    )


if __name__ == "__main__":
    main()
