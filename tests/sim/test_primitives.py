"""Pick and place primitives: motions that log their failures, the grasp, one release."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.sim.primitives import PARK_TIP, Arm
from idfra.sim.robot import MotionStatus, UR5e, down_orientation
from idfra.sim.suction import Suction
from idfra.sim.world import BlockSpec, World, pose_matrix

CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))


@pytest.fixture
def arm() -> Iterator[Arm]:
    with World() as world:
        robot = UR5e(world)
        yield Arm(world, robot, Suction(world, robot))


def _cube_at(arm: Arm, x: float, y: float) -> int:
    body = arm.world.add_block(CUBE, (x, y, 0.0125), np.eye(3))
    arm.world.settle(max_seconds=0.3)
    return body


def test_an_unreachable_motion_is_logged_with_what_the_arm_was_doing(arm):
    far = pose_matrix((2.0, 0.0, 0.3), down_orientation(0.0))
    outcome = arm.line(far, 3, "reach across the room")
    assert outcome.status is MotionStatus.IK_FAILED
    assert [(e.type, e.block) for e in arm.events] == [("ik_failed", 3)]
    assert arm.events[0].detail.startswith("reach across the room")


def test_a_pick_holds_the_block_at_transit_height(arm):
    body = _cube_at(arm, 0.1, -0.6)
    assert arm.pick(0, body)
    assert arm.suction.held == body
    assert arm.robot.tip_pose()[2, 3] >= arm.transit_tip_z(body) - 1e-3
    assert arm.world.pose(body)[2, 3] > 0.05
    assert arm.events == []


def test_lower_and_release_sets_the_block_down_and_lets_go(arm):
    body = _cube_at(arm, 0.1, -0.6)
    assert arm.pick(0, body)
    grip = arm.suction.held_offset()
    assert grip is not None
    goal = pose_matrix((0.0, -0.5, 0.0125 + arm.motion.release_gap_m), np.eye(3))
    above = goal.copy()
    above[2, 3] += 0.05
    assert arm.line(above, 0, "hover", attached=grip).status.ok
    outcome = arm.lower_and_release(goal, 0, body, grip, "set down")
    assert outcome.status.ok
    assert arm.suction.held is None
    arm.world.settle(max_seconds=0.5)
    assert np.linalg.norm(arm.world.pose(body)[:3, 3] - [0.0, -0.5, 0.0125]) < 0.003


def test_park_lets_go_and_moves_beside_the_robot(arm):
    body = _cube_at(arm, 0.1, -0.6)
    assert arm.pick(0, body)
    arm.park()
    assert arm.suction.held is None
    tip = arm.robot.tip_pose()[:3, 3]
    assert np.linalg.norm(tip[:2] - PARK_TIP[:2]) < 0.01
