"""Collision-aware motion: a transit that would hit a placed tall block goes over it; a way
down through a block is refused before the arm moves."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.config import PATH_CLEARANCE_M
from idfra.sim.clearpath import Hit, PathCheck
from idfra.sim.primitives import Arm
from idfra.sim.robot import UR5e
from idfra.sim.suction import Suction
from idfra.sim.world import BlockSpec, World, pose_matrix

CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))
TOWER = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.2))
LINTEL = BlockSpec(Shape.CUBOID, (0.1, 0.025, 0.025))


@pytest.fixture
def arm() -> Iterator[Arm]:
    with World() as world:
        robot = UR5e(world)
        made = Arm(world, robot, Suction(world, robot))
        made.paths = PathCheck(world, robot)
        yield made


def _held_cube(arm: Arm) -> tuple[int, np.ndarray]:
    body = arm.world.add_block(CUBE, (0.12, -0.55, 0.0125), np.eye(3))
    arm.world.settle(max_seconds=0.3)
    assert arm.pick(0, body)
    grip = arm.believed_grip()
    assert grip is not None
    return body, grip


def _target_beyond(arm: Arm, body: int, x: float) -> np.ndarray:
    now = arm.world.pose(body)
    return pose_matrix((x, now[1, 3], now[2, 3]), now[:3, :3])


def test_a_straight_transit_through_a_tall_block_is_raised_over_it(arm):
    body, grip = _held_cube(arm)
    tower = arm.world.add_block(TOWER, (0.0, -0.55, 0.1), np.eye(3))  # stands in the way
    before = arm.world.pose(tower)
    target = _target_beyond(arm, body, -0.12)
    straight = arm._legs_hit([target], grip, body, arm.obstacles(body), PATH_CLEARANCE_M)
    assert isinstance(straight, Hit)  # the straight line of today's transit hits the tower
    assert straight.what == "the arm" and straight.obstacle == tower  # the tool rod, first
    outcome = arm.transit(target, 0, "carry", attached=grip, held=body)
    assert outcome is not None and outcome.status.ok
    assert arm.detours == 1 and arm.events == []
    assert arm.suction.held == body
    assert np.linalg.norm(arm.world.pose(tower)[:3, 3] - before[:3, 3]) < 1e-4
    reached = arm.world.pose(body)[:3, 3]
    assert np.linalg.norm(reached - target[:3, 3]) < 0.003


def test_a_clear_straight_transit_stays_straight(arm):
    body, grip = _held_cube(arm)
    target = _target_beyond(arm, body, -0.12)
    outcome = arm.transit(target, 0, "carry", attached=grip, held=body)
    assert outcome is not None and outcome.status.ok
    assert arm.detours == 0 and arm.events == []


def test_no_clear_path_when_the_target_is_inside_a_block(arm):
    body, grip = _held_cube(arm)
    target = _target_beyond(arm, body, -0.12)
    wall = arm.world.add_block(TOWER, (-0.12, -0.55, 0.1), np.eye(3))  # around the target
    tip = arm.robot.tip_pose()
    assert arm.transit(target, 4, "carry", attached=grip, held=body) is None
    assert [(e.type, e.block) for e in arm.events] == [("no_clear_path", 4)]
    # the first candidate's (the straight line's) first hit is the one reported
    assert arm.events[0].detail.startswith("carry: the arm would come 2.1 mm from body ")
    assert f"from body {wall} (tip at -0.092, -0.550, 0.120 m)" in arm.events[0].detail
    assert np.linalg.norm(arm.robot.tip_pose()[:3, 3] - tip[:3, 3]) < 1e-4  # never moved
    assert arm.detours == 0


def test_a_way_down_through_a_block_is_refused_and_one_beside_a_neighbour_is_not(arm):
    body, grip = _held_cube(arm)
    goal = pose_matrix((0.0, -0.5, 0.0125 + arm.motion.release_gap_m), np.eye(3))
    hover = goal.copy()
    hover[2, 3] += 0.04
    neighbour = arm.world.add_block(CUBE, (0.025, -0.5, 0.0125), np.eye(3))  # flush beside
    assert arm.column_clear([hover, goal], 0, "lower", grip, body)
    lintel = arm.world.add_block(LINTEL, (0.0, -0.5, 0.04), np.eye(3))  # over the target
    assert not arm.column_clear([hover, goal], 0, "lower", grip, body)
    assert [e.type for e in arm.events] == ["no_clear_path"]
    assert f"from body {lintel}" in arm.events[0].detail
    assert neighbour != lintel
