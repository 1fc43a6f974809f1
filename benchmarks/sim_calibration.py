"""The simulation's tipping boundaries against rigid statics, PyBullet's defaults and ours.

For each family of plans with a known rigid tipping boundary (a 5-column tower, a 5-high
stair, a cube and a slab on a post, a deck on one pier, a cylinder on a cube, a
counterweighted cantilever), bisects the parameter at which the simulation (``idfra.physics``)
first calls the plan unstable and prints it beside the rigid value, for PyBullet's default
contact model (1 mm collision margin, 50 solver iterations) and for the
calibrated one (``PhysicsParams``).

Run: .venv/bin/python benchmarks/sim_calibration.py [--steps 9]
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from benchmarks.statics_vs_sim import PYBULLET_DEFAULTS, Block, box, disc

from idfra.config import PHYSICS, PhysicsParams
from idfra.geometry import resolve_heights
from idfra.physics import check_stability
from idfra.plan import parse_plan


def tower5(shift: float) -> list[Block]:
    return [box(i * shift, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)]


def stair5(shift: float) -> list[Block]:
    return [box(i * shift, 0, 12.5 + 25 * i, (50, 25, 25)) for i in range(5)]


def cube_on_post(offset: float) -> list[Block]:
    return [box(0, 0, 25, (25, 25, 50)), box(offset, 0, 62.5, (25, 25, 25))]


def slab_on_post(offset: float) -> list[Block]:
    return [box(0, 0, 25, (25, 25, 50)), box(offset, 0, 62.5, (50, 25, 25))]


def deck(offset: float) -> list[Block]:
    return [box(0, 0, 25, (25, 25, 50)), box(offset, 0, 62.5, (100, 25, 25))]


def cylinder_on_cube(offset: float) -> list[Block]:
    return [box(0, 0, 12.5, (25, 25, 25)), disc(offset, 0, 45, 20, 40)]


def cantilever(pull: float) -> list[Block]:
    # counterweights at x = -pull over a beam centred 30 mm out: tips once pull < 5 mm
    return [
        box(0, 0, 25, (25, 25, 50)),
        box(30, 0, 62.5, (100, 25, 25)),
        box(-pull, 0, 87.5, (50, 25, 25)),
        box(-pull, 0, 112.5, (50, 25, 25)),
    ]


# name: (plan of the parameter, a standing value, a falling value, the rigid boundary)
CASES: dict[str, tuple[Callable[[float], list[Block]], float, float, float]] = {
    "tower, 5 columns": (tower5, 3.0, 7.0, 5.0),
    "stair, 5 steps": (stair5, 7.0, 13.0, 10.0),
    "cube on post": (cube_on_post, 10.0, 15.0, 12.5),
    "slab on post": (slab_on_post, 10.0, 15.0, 12.5),
    "deck on a pier": (deck, 10.0, 15.0, 12.5),
    "cylinder on cube": (cylinder_on_cube, 10.0, 15.0, 12.5),
    "cantilever": (cantilever, 7.0, 3.0, 5.0),
}


def stands(blocks: list[Block], params: PhysicsParams) -> bool:
    return check_stability(resolve_heights(parse_plan(blocks, source="calibration")), params).stable


def boundary(case: str, params: PhysicsParams, steps: int) -> float:
    """The simulated boundary, bisected to (range) / 2^steps."""
    make, standing, falling, _ = CASES[case]
    for _ in range(steps):
        middle = (standing + falling) / 2.0
        if stands(make(middle), params):
            standing = middle
        else:
            falling = middle
    return (standing + falling) / 2.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--steps", type=int, default=9, help="bisection steps per boundary")
    args = parser.parse_args()
    print(
        f"{'plan':>17} {'rigid mm':>9} {'defaults mm':>12} {'error':>7} {'ours mm':>8} {'error':>7}"
    )
    for case, (_, _, _, rigid) in CASES.items():
        before = boundary(case, PYBULLET_DEFAULTS, args.steps)
        after = boundary(case, PHYSICS, args.steps)
        print(
            f"{case:>17} {rigid:>9.2f} {before:>12.2f} {before - rigid:>+7.2f} "
            f"{after:>8.2f} {after - rigid:>+7.2f}"
        )
    print("error: simulated minus rigid (for the cantilever, the counterweights' pull)")


if __name__ == "__main__":
    main()
