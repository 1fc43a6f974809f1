"""Statics against simulation on plans near their tipping and sliding boundaries.

Generates a seeded corpus of plans from families whose stability boundary is known
(overhangs, offset towers, stairs, counterweighted cantilevers, decks on piers, cylinders on
cubes, turned blocks, a cube leaning on a neighbour that only friction at its base can
hold), each parameter drawn across its boundary. Every plan is judged by the exact static
equilibrium (``idfra.statics``) and by the simulation (``idfra.physics``); the script prints
how often they agree, per family, and writes an image of every disagreement (planned pose
left, after settling right) to ``--out``.

``--contact pybullet`` simulates with PyBullet's default contact model instead of the
calibrated one (``PhysicsParams``), to compare.

Run: .venv/bin/python benchmarks/statics_vs_sim.py [--per-family 40] [--out DIR]
     [--contact calibrated|pybullet]
"""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any

import numpy as np
from PIL import Image, ImageDraw

from idfra.config import PHYSICS
from idfra.geometry import resolve_heights
from idfra.physics import check_stability
from idfra.plan import AssemblyPlan, parse_plan
from idfra.render import render_plan, save_png
from idfra.statics import check_equilibrium

Block = dict[str, Any]
# PyBullet's own contact model: 1 mm collision margin, 50 solver iterations
PYBULLET_DEFAULTS = replace(PHYSICS, collision_margin_m=0.001, solver_iterations=50)
Family = Callable[[np.random.Generator], tuple[list[Block], float]]


def box(x: float, y: float, z: float, dims: tuple[float, float, float], yaw: float = 0.0) -> Block:
    return {
        "name": "block",
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "color": [0.75, 0.45, 0.2, 1.0],
        "position": {"x": x, "y": y, "z": z},
        "yaw": yaw,
    }


def disc(x: float, y: float, z: float, radius: float, height: float) -> Block:
    return {
        "name": "disc",
        "shape": "cylinder",
        "dimensions": {"radius": radius, "height": height},
        "color": [0.2, 0.45, 0.8, 1.0],
        "position": {"x": x, "y": y, "z": z},
        "yaw": 0.0,
    }


def across(rng: np.random.Generator, boundary: float, spread: float = 0.15) -> float:
    """A parameter drawn within ±spread (relative) of its boundary."""
    return float(boundary * (1.0 + rng.uniform(-spread, spread)))


def overhang(rng: np.random.Generator) -> tuple[list[Block], float]:
    width = float(rng.choice([25.0, 40.0, 50.0]))
    top = float(rng.choice([25.0, 50.0]))
    offset = across(rng, width / 2.0)
    return [box(0, 0, 25, (width, 25, 50)), box(offset, 0, 62.5, (top, 25, 25))], offset


def tower(rng: np.random.Generator) -> tuple[list[Block], float]:
    n = int(rng.integers(3, 6))
    # blocks above interface 1 have their centre (n) / 2 shifts out: boundary 12.5 / that
    shift = across(rng, 12.5 / (n / 2.0))
    return [box(i * shift, 0, 25 + 50 * i, (25, 25, 50)) for i in range(n)], shift


def stair(rng: np.random.Generator) -> tuple[list[Block], float]:
    n = int(rng.integers(3, 6))
    shift = across(rng, 25.0 / (n / 2.0))
    return [box(i * shift, 0, 12.5 + 25 * i, (50, 25, 25)) for i in range(n)], shift


def cantilever(rng: np.random.Generator) -> tuple[list[Block], float]:
    # beam 100 long centred at 30 on a 25 wide post; two 50 x 25 x 25 counterweights at c:
    # balance when (62.5 * 30 + 62.5 c) / 125 = 12.5, c = -5
    weight_x = -5.0 + rng.uniform(-4.0, 4.0)
    return [
        box(0, 0, 25, (25, 25, 50)),
        box(30, 0, 62.5, (100, 25, 25)),
        box(weight_x, 0, 87.5, (50, 25, 25)),
        box(weight_x, 0, 112.5, (50, 25, 25)),
    ], weight_x


def deck(rng: np.random.Generator) -> tuple[list[Block], float]:
    # a deck resting on one pier only (the other too low to touch): tips past the pier edge
    length = float(rng.choice([100.0, 125.0]))
    offset = across(rng, 12.5)
    return [box(0, 0, 25, (25, 25, 50)), box(offset, 0, 62.5, (length, 25, 25))], offset


def cylinder_on_cube(rng: np.random.Generator) -> tuple[list[Block], float]:
    offset = across(rng, 12.5)
    return [box(0, 0, 12.5, (25, 25, 25)), disc(offset, 0, 45, 20, 40)], offset


def turned(rng: np.random.Generator) -> tuple[list[Block], float]:
    # a square cube on one turned 45 degrees, moved towards a corner of the diamond below:
    # it tips once its centre passes that corner, 12.5 √2 mm out
    along = across(rng, 12.5 * math.sqrt(2.0))
    return [box(0, 0, 12.5, (25, 25, 25), 45.0), box(along, 0, 37.5, (25, 25, 25))], along


def lean(rng: np.random.Generator) -> tuple[list[Block], float]:
    # a cube past its support's edge leaning on a post: the post's push must be carried by
    # friction at the cube's base; a shorter post pushes lower and needs more friction
    post = float(rng.uniform(28.0, 50.0))
    offset = float(rng.uniform(12.5, 22.0))
    gap = offset + 12.5 + 12.5
    return [
        box(0, 0, 12.5, (25, 25, 25)),
        box(gap, 0, post / 2.0, (25, 25, post)),
        box(offset, 0, 37.5, (25, 25, 25)),
    ], offset


FAMILIES: dict[str, Family] = {
    "overhang": overhang,
    "tower": tower,
    "stair": stair,
    "cantilever": cantilever,
    "deck": deck,
    "cylinder": cylinder_on_cube,
    "turned": turned,
    "lean": lean,
}


def disagreement_image(plan: AssemblyPlan, caption: str, path: Path) -> None:
    planned = render_plan(plan, view="front", size=256)
    settled = render_plan(plan, view="front", size=256, settle=True)
    image = Image.fromarray(np.hstack([planned, settled]))
    ImageDraw.Draw(image).text((6, 6), caption, fill=(0, 0, 0))
    save_png(np.asarray(image), path)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--per-family", type=int, default=40)
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--out", type=Path, default=Path("benchmarks/output/statics_vs_sim"))
    parser.add_argument("--contact", choices=["calibrated", "pybullet"], default="calibrated")
    args = parser.parse_args()
    params = PHYSICS if args.contact == "calibrated" else PYBULLET_DEFAULTS
    args.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(args.seed)
    total = agree = 0
    rows = []
    for name, family in FAMILIES.items():
        counts = {"both stable": 0, "both fall": 0, "statics only": 0, "sim only": 0}
        for k in range(args.per_family):
            blocks, parameter = family(rng)
            plan = resolve_heights(parse_plan(blocks, source=name))
            statics = check_equilibrium(plan).equilibrium
            sim = check_stability(plan, params).stable
            key = (
                ("both stable" if sim else "statics only")
                if statics
                else ("sim only" if sim else "both fall")
            )
            counts[key] += 1
            if statics != sim:
                caption = f"{name} p={parameter:.2f}: statics {statics}, sim {sim}"
                disagreement_image(plan, caption, args.out / f"{name}_{k:03d}.png")
        n = sum(counts.values())
        same = counts["both stable"] + counts["both fall"]
        total += n
        agree += same
        rows.append((name, n, same, counts))
    print(
        f"{'family':>11} {'plans':>6} {'agree':>6} {'both ok':>8} {'both fall':>9} "
        f"{'statics only':>12} {'sim only':>8}"
    )
    for name, n, same, c in rows:
        print(
            f"{name:>11} {n:>6} {same:>6} {c['both stable']:>8} {c['both fall']:>9} "
            f"{c['statics only']:>12} {c['sim only']:>8}"
        )
    print(f"{'all':>11} {total:>6} {agree:>6}   agreement {100.0 * agree / total:.1f} %")
    print(f"images of the disagreements: {args.out}")


if __name__ == "__main__":
    main()
