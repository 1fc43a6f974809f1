"""idfra's statics against an independent peer: compas_cra's rigid-block equilibrium (RBE).

compas_cra (Kao et al. 2022, PyPI ``compas-cra``, IPOPT inside its wheel) solves rigid-block
equilibrium as a quadratic program that allows tension at a heavy penalty; the joints where
tension remains are the ones that open. This script generates plans (staggered towers of
cubes and tall blocks, in x, y or both, some near the tipping boundary), and compares:

- the verdict: idfra's ``check_equilibrium`` against "the peer needs no tension";
- the joints that open: idfra's ``failing_contacts`` against the peer's tensioned interfaces;
- the tilt margin: the peer, solved on the whole scene tilted by idfra's margin ± a step in
  idfra's worst direction, must stand just below it and fail just above it. Where idfra's
  margin is the sliding limit of its inscribed friction pyramid (atan(μ cos(π/facets)) between
  two edges), the peer's own friction linearisation decides instead; those are counted apart.

compas_cra is a dev-only dependency (the ``peer`` extra), not part of ``make test``:

    pip install -e '.[peer]'
    nice -n 10 python benchmarks/statics_vs_cra.py --plans 40
"""

from __future__ import annotations

import argparse
import contextlib
import io
import math
import random
import sys
import time
from dataclasses import dataclass

import numpy as np

from idfra.config import FRICTION_CONE_FACETS, PHYSICS
from idfra.geometry import resolve_heights
from idfra.joints import analyse_joints
from idfra.margins import tilt_margins
from idfra.plan import AssemblyPlan, parse_plan
from idfra.statics import GROUND_BODY, plan_contacts, prefix_equilibria

MU = PHYSICS.lateral_friction**2  # the μ idfra uses for every contact
TENSION_SHARE = 1e-4  # peer tension above this share of the structure's weight: the joint opens
TILT_STEP_DEG = 0.5  # the peer is asked this far below and above idfra's tilt margin
# idfra's least sliding limit: between two edges of the inscribed pyramid
SLIDING_DEG = math.degrees(math.atan(MU * math.cos(math.pi / FRICTION_CONE_FACETS)))


def _block(x: float, y: float, dims: tuple[float, float, float]) -> dict[str, object]:
    return {
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "position": {"x": x, "y": y},
        "yaw": 0,
    }


def generated_plans(count: int, seed: int) -> list[tuple[str, AssemblyPlan]]:
    """Staggered towers: 2-5 levels, a stagger per level, some within 0.3 mm of tipping."""
    rng = random.Random(seed)
    plans = []
    for k in range(count):
        levels = rng.randint(2, 5)
        tall = rng.random() < 0.4
        dims = (25.0, 25.0, 50.0 if tall else 25.0)
        axis = rng.choice(["x", "y", "xy"])
        step = rng.uniform(2.0, 9.0)
        if rng.random() < 0.5:  # near the boundary of the lowest joint that carries the rest
            # blocks 1..n-1 over block 0: their centre of mass at step (n)/2 must reach 12.5
            step = 2 * 12.5 / levels + rng.uniform(-0.3, 0.3)
        x = y = 0.0
        blocks = []
        for _ in range(levels):
            blocks.append(_block(x, y, dims))
            if "x" in axis:
                x += step
            if "y" in axis:
                y += step * (0.5 if axis == "xy" else 1.0)
        label = f"{levels}-high {'tall ' if tall else ''}tower, {step:.2f} mm along {axis}"
        plans.append((f"{k:03d} {label}", resolve_heights(parse_plan(blocks, source=label))))
    return plans


@dataclass
class IdfraView:
    stands: bool
    opens: set[tuple[int, int]]  # (upper, lower), lower -1 for the table
    tilt_deg: float
    tilt_direction_deg: float | None
    seconds: float


def idfra_view(plan: AssemblyPlan) -> IdfraView:
    start = time.perf_counter()
    prefixes = prefix_equilibria(plan)
    standing = [p.equilibrium for p in prefixes]
    blocks, contacts = plan_contacts(plan)
    analysis = analyse_joints(blocks, contacts)
    tilt = tilt_margins(plan, standing)[-1]
    seconds = time.perf_counter() - start
    opens = {(f.upper, f.lower) for f in analysis.failing}
    return IdfraView(standing[-1], opens, tilt.degrees, tilt.direction_deg, seconds)


def _peer_assembly(plan: AssemblyPlan, tilt_deg: float, direction_deg: float) -> object:
    """The plan as a compas_cra assembly on a support slab, the scene tilted by ``tilt_deg``
    so that gravity leans towards ``direction_deg`` (metres)."""
    from compas.geometry import Box, Frame, Rotation
    from compas_assembly.datastructures import Block
    from compas_cra.algorithms import assembly_interfaces_numpy
    from compas_cra.datastructures import CRA_Assembly

    assembly = CRA_Assembly()
    ground = Box(0.4, 0.4, 0.01, frame=Frame([0, 0, -0.005], [1, 0, 0], [0, 1, 0]))
    assembly.add_block(Block.from_shape(ground), node=0)
    for k, block in enumerate(plan.blocks):
        ex, ey, ez = (v / 1000.0 for v in block.extents_mm)
        assert block.position.z is not None
        centre = [block.position.x / 1000.0, block.position.y / 1000.0, block.position.z / 1000.0]
        yaw = math.radians(block.yaw)
        frame = Frame(centre, [math.cos(yaw), math.sin(yaw), 0], [-math.sin(yaw), math.cos(yaw), 0])
        assembly.add_block(Block.from_shape(Box(ex, ey, ez, frame=frame)), node=k + 1)
    assembly.set_boundary_conditions([0])
    if tilt_deg:
        # tilting the scene by θ about the axis normal to d lowers its d side: gravity gains
        # a component along d, as a table tilted downhill towards d
        d = math.radians(direction_deg)
        axis = [-math.sin(d), math.cos(d), 0.0]
        assembly.transform(Rotation.from_axis_and_angle(axis, math.radians(tilt_deg)))
    with contextlib.redirect_stdout(io.StringIO()):
        assembly_interfaces_numpy(assembly, nmax=10, amin=1e-6, tmax=1e-4)
    return assembly


@dataclass
class PeerView:
    stands: bool
    opens: set[tuple[int, int]]
    seconds: float


def peer_view(plan: AssemblyPlan, tilt_deg: float = 0.0, direction_deg: float = 0.0) -> PeerView:
    from compas_cra.equilibrium import rbe_solve

    start = time.perf_counter()
    assembly = _peer_assembly(plan, tilt_deg, direction_deg)
    density = PHYSICS.density_kg_m3
    with contextlib.redirect_stdout(io.StringIO()):
        rbe_solve(assembly, mu=MU, density=density)
    seconds = time.perf_counter() - start
    weight = sum(density * np.prod(b.extents_mm) / 1e9 for b in plan.blocks)
    opens = set()
    for u, v in assembly.graph.edges():  # type: ignore[attr-defined]
        interfaces = assembly.graph.edge_attribute((u, v), "interfaces")  # type: ignore[attr-defined]
        tension = sum(f["c_nn"] for i in interfaces for f in i.forces)
        if tension > TENSION_SHARE * weight:
            low, high = sorted((u, v))
            # node 0 is the table; block k is node k + 1, and the upper block is the later one
            opens.add((high - 1, GROUND_BODY if low == 0 else low - 1))
    return PeerView(not opens, opens, seconds)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--plans", type=int, default=40)
    parser.add_argument("--seed", type=int, default=19)
    parser.add_argument("--no-tilt", action="store_true", help="skip the tilt-margin probes")
    args = parser.parse_args(argv)
    try:
        import compas_cra  # noqa: F401
    except ImportError:
        print("compas_cra is not installed: pip install -e '.[peer]'", file=sys.stderr)
        return 2
    plans = generated_plans(args.plans, args.seed)
    verdicts = joints = tilt_ok = tilt_asked = sliding_ok = sliding_asked = 0
    idfra_s = peer_s = 0.0
    disagreements = []
    for name, plan in plans:
        ours = idfra_view(plan)
        theirs = peer_view(plan)
        idfra_s += ours.seconds
        peer_s += theirs.seconds
        verdicts += ours.stands == theirs.stands
        joints += ours.opens == theirs.opens
        if ours.stands != theirs.stands or ours.opens != theirs.opens:
            disagreements.append(
                f"{name}: idfra {ours.stands} {sorted(ours.opens)}, "
                f"peer {theirs.stands} {sorted(theirs.opens)}"
            )
        if args.no_tilt or not ours.stands or ours.tilt_direction_deg is None:
            continue
        below = peer_view(plan, max(ours.tilt_deg - TILT_STEP_DEG, 0.0), ours.tilt_direction_deg)
        above = peer_view(plan, ours.tilt_deg + TILT_STEP_DEG, ours.tilt_direction_deg)
        agrees = below.stands and not above.stands
        if ours.tilt_deg >= SLIDING_DEG - 0.01:  # sliding: the friction linearisations decide
            sliding_asked += 1
            sliding_ok += agrees
        else:
            tilt_asked += 1
            tilt_ok += agrees
        if not agrees:
            disagreements.append(
                f"{name}: tilt margin {ours.tilt_deg:.2f}° towards {ours.tilt_direction_deg:g}°: "
                f"peer stands {below.stands} at -{TILT_STEP_DEG}°, {above.stands} at "
                f"+{TILT_STEP_DEG}°"
            )
    n = len(plans)
    standing = sum(1 for _, p in plans if prefix_equilibria(p)[-1].equilibrium)
    print(f"plans: {n} ({standing} in equilibrium by idfra), seed {args.seed}")
    print("| measure | agree | of |")
    print("|---|---|---|")
    print(f"| verdict (equilibrium or not) | {verdicts} | {n} |")
    print(f"| joints that open (same set) | {joints} | {n} |")
    if not args.no_tilt:
        print(f"| tilt margin, tipping (peer stands at -{TILT_STEP_DEG}°, fails at "
              f"+{TILT_STEP_DEG}°) | {tilt_ok} | {tilt_asked} |")  # fmt: skip
        print(f"| tilt margin, sliding at {SLIDING_DEG:.2f}° (same test) | {sliding_ok} "
              f"| {sliding_asked} |")  # fmt: skip
    print(f"time per plan: idfra {1e3 * idfra_s / n:.1f} ms (verdict, joints, tilt margins of "
          f"every prefix), peer {1e3 * peer_s / n:.1f} ms (one RBE solve)")  # fmt: skip
    for line in disagreements:
        print(f"  differs: {line}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
