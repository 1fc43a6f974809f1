"""The suction cup: attaching keeps the block where it is, relative to the tip."""

from __future__ import annotations

import numpy as np

from idfra.blocks import Shape
from idfra.inventory import yaw_matrix
from idfra.sim.kinematics import rotation_angle
from idfra.sim.robot import UR5e, down_orientation
from idfra.sim.suction import Suction
from idfra.sim.world import BlockSpec, World, pose_matrix


def test_attach_keeps_the_blocks_pose_relative_to_the_tip():
    with World() as world:
        robot = UR5e(world)
        suction = Suction(world, robot)
        spec = BlockSpec(Shape.CUBOID, (0.05, 0.025, 0.025))
        body = world.add_block(spec, (0.1, -0.6, 0.0125), yaw_matrix(40.0))
        world.settle(max_seconds=0.3)
        above = pose_matrix((0.105, -0.598, 0.06), down_orientation(0.2))
        assert robot.move_line(above).status.ok
        touch = pose_matrix((0.105, -0.598, 0.01), down_orientation(0.2))
        outcome = robot.move_line(touch, speed=0.1, stop=lambda: suction.touching() is not None)
        assert outcome.status == "stopped"
        before = world.pose(body)
        assert suction.activate() == body
        world.step(20)
        after = world.pose(body)
        assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 5e-4
        assert rotation_angle(after[:3, :3], before[:3, :3]) < np.radians(0.5)
        grip = suction.held_offset()
        lifted = robot.tip_pose()
        lifted[2, 3] += 0.1
        lifted[:3, :3] = down_orientation(1.2)
        assert robot.move_line(lifted).status.ok
        assert suction.check_grasp(tol_m=1e-3)
        offset = suction.held_offset()
        assert rotation_angle(offset[:3, :3], grip[:3, :3]) < np.radians(0.5)
        assert world.pose(body)[2, 3] > 0.09
