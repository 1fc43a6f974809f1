"""The UR5e: the arm's clearance probe."""

from __future__ import annotations

import numpy as np

from idfra.blocks import Shape
from idfra.sim import kinematics
from idfra.sim.robot import UR5e, down_orientation
from idfra.sim.world import BlockSpec, World, pose_matrix


def test_arm_clearance_probe_sees_a_block_and_moves_nothing():
    with World() as world:
        robot = UR5e(world)
        spec = BlockSpec(Shape.CUBOID, (0.09, 0.07, 0.02))
        body = world.add_block(spec, (0.0, -0.45, 0.01), np.eye(3))
        touching = kinematics.solve_tip(
            pose_matrix((0.0, -0.45, 0.021), down_orientation(0)), robot.home
        )
        assert touching is not None
        before = robot.joint_positions()
        assert robot.clearance(touching, [body]) < 1e-3
        assert robot.clearance(robot.home, [body]) > 0.05
        assert np.array_equal(robot.joint_positions(), before)
