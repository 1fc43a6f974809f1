"""Re-orientation: staging spots, and blocks turned onto the face the plan asks for."""

from __future__ import annotations

import math
from collections.abc import Iterator

import numpy as np
import pytest
from shapely.geometry import Point

from idfra.blocks import Shape, load_blockset
from idfra.config import MOTION, STAGING_GRID, StagingGrid
from idfra.plan import parse_plan
from idfra.sim.executor import execute_plan
from idfra.sim.primitives import Arm
from idfra.sim.reorient import staging_spots, turn
from idfra.sim.robot import UR5e
from idfra.sim.suction import Suction
from idfra.sim.tasks import BlockTask
from idfra.sim.world import BlockSpec, World

HOUSE = load_blockset("house")
POST = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.05))


@pytest.fixture
def arm() -> Iterator[Arm]:
    with World() as world:
        robot = UR5e(world)
        yield Arm(world, robot, Suction(world, robot))


def _post_at(arm: Arm, x: float, y: float) -> int:
    body = arm.world.add_block(POST, (x, y, 0.025), np.eye(3))
    arm.world.settle(max_seconds=0.3)
    return body


def _plan_of_one(x: float, y: float, z: float, px: float, py: float):
    block = {
        "shape": "cuboid",
        "dimensions": {"x": x, "y": y, "z": z},
        "position": {"x": px, "y": py},
    }
    return parse_plan([block], source="test")


def test_staging_spots_are_in_reach_and_clear_of_every_block(arm):
    held = _post_at(arm, 0.1, -0.6)
    other = _post_at(arm, 0.2, -0.55)
    radius = float(np.linalg.norm(POST.extents_m)) / 2.0
    spots = staging_spots(arm, held, [], radius)
    assert spots
    footprint = arm.world.footprint(other)
    for x, y in spots:
        assert MOTION.staging_min_reach_m <= math.hypot(x, y) <= MOTION.staging_max_reach_m
        assert not Point(x, y).buffer(radius).intersects(footprint)
    # a grid point right at the other block is never offered
    assert not any(np.allclose(s, (0.2, -0.56)) for s in spots)


def test_staging_spots_come_from_the_grid(arm):
    held = _post_at(arm, 0.1, -0.6)
    one_point = StagingGrid(x_min_m=-0.2, x_max_m=-0.2, y_min_m=-0.5, y_max_m=-0.5)
    spots = staging_spots(arm, held, [], 0.03, one_point)
    assert [tuple(s) for s in spots] == [(-0.2, -0.5)]
    full = staging_spots(arm, held, [], 0.03, STAGING_GRID)
    assert len(full) > 10


def test_a_turn_without_a_reachable_spot_fails_and_says_why(arm):
    body = _post_at(arm, 0.1, -0.6)
    assert arm.pick(0, body)
    out_of_reach = StagingGrid(x_min_m=0.0, x_max_m=0.0, y_min_m=-0.2, y_max_m=-0.2)
    task = BlockTask(0, "post", "post_1", (0.0, 0.0, 12.5))
    assert not turn(arm, task, body, np.array([1.0, 0.0, 0.0]), [], out_of_reach)
    assert [e.type for e in arm.events] == ["reorientation_failed"]


def test_a_laid_down_block_lies_on_its_side():
    result = execute_plan(_plan_of_one(50, 25, 25, 0, 0), HOUSE, seed=2, record=False)
    assert result.success, result.events
    assert abs(result.blocks[0].final_mm[2] - 12.5) < 2.0


def test_a_stood_up_block_stands_on_its_end():
    result = execute_plan(_plan_of_one(25, 25, 100, 10, 10), HOUSE, seed=3, record=False)
    assert result.success, result.events
    assert abs(result.blocks[0].final_mm[2] - 50.0) < 2.0
