"""Blox-Net's stability check: place the plan block by block, report the first fall.

Blox-Net (reference §2.3) simulates each prefix of the build order and names the first
newest block that moves. Here every block of the prefix counts (a new block that knocks
an earlier one over is caught too), and the fall is measured after settling, in x, y and z,
so the correction can be told how far the block went.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

from idfra.config import PHYSICS, PhysicsParams
from idfra.geometry import resolve_heights
from idfra.physics import MAX_PREFIX_CHECK_BLOCKS, PLACE_TOLERANCE, StabilityWorld
from idfra.plan import AssemblyPlan


@dataclass(frozen=True)
class Instability:
    """The first block that left its place while the plan was built in order."""

    index: int  # the block that moved (0-based build step)
    name: str
    placed_index: int  # the block just placed when it moved
    placed_name: str
    moved_mm: tuple[float, float, float]  # where it ended up minus where it was planned
    displacement_mm: float
    rotation_change_rad: float

    def to_json(self) -> dict[str, Any]:
        return {
            "index": self.index,
            "name": self.name,
            "placed_index": self.placed_index,
            "placed_name": self.placed_name,
            "moved_mm": [round(v, 2) for v in self.moved_mm],
            "displacement_mm": round(self.displacement_mm, 2),
            "rotation_change_rad": round(self.rotation_change_rad, 4),
        }


def first_unstable(plan: AssemblyPlan, params: PhysicsParams = PHYSICS) -> Instability | None:
    """The first block to fall while the plan is built prefix by prefix; None if all stand.

    Plans longer than ``MAX_PREFIX_CHECK_BLOCKS`` are checked on that many first blocks.
    """
    plan = resolve_heights(plan)
    with StabilityWorld(params, tolerance=PLACE_TOLERANCE) as world:
        for i, block in enumerate(plan.blocks[:MAX_PREFIX_CHECK_BLOCKS]):
            world.add(block)
            world.reset_to_plan()
            if world.settle(stop_when_unstable=True).stable:
                continue
            # let the fall finish, so the displacement is where the block came to rest
            drifts = world.settle(stop_when_unstable=False).drifts
            moved = [j for j, d in enumerate(drifts) if not d.within(PLACE_TOLERANCE)]
            j = i if i in moved or not moved else moved[0]
            now, _ = world.client.getBasePositionAndOrientation(world.bodies[j])
            delta = 1000.0 * (np.asarray(now) - np.asarray(world.poses[j][0]))
            return Instability(
                index=j,
                name=plan.blocks[j].name,
                placed_index=i,
                placed_name=block.name,
                moved_mm=(float(delta[0]), float(delta[1]), float(delta[2])),
                displacement_mm=drifts[j].displacement_mm,
                rotation_change_rad=drifts[j].rotation_change_rad,
            )
    return None
