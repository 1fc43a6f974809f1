"""Suction cup: attach on contact, keeping the block exactly where it is relative to the tip.

The fixed constraint's parent frame is the block's pose in the tip link's frame, measured at
the moment of attaching (PyBullet reads constraint frames in each link's *COM* frame: the
tip link's COM frame is taken from ``getLinkState``, and a block's base frame is its COM), and
the child frame is the identity: nothing jumps (the original code passed world-frame vectors
here and held blocks mirrored above the tip; reference §4.4).
"""

from __future__ import annotations

import numpy as np

from idfra.bullet import pybullet
from idfra.config import SUCTION_MAX_FORCE_N, SUCTION_TOUCH_DISTANCE_M
from idfra.sim.robot import UR5e
from idfra.sim.world import World, matrix_to_quat

GRASP_SLIP_TOL_M = 0.005  # a held block this far from where it was gripped has slipped


class Suction:
    """The cup at the robot's ``suction_tip``."""

    def __init__(self, world: World, robot: UR5e) -> None:
        self.world = world
        self.robot = robot
        self.cid = world.cid
        self.constraint: int | None = None
        self.held: int | None = None
        self.grip: np.ndarray | None = None  # held body's pose in the tip frame

    def touching(self) -> int | None:
        """A non-robot body in contact with the cup (or the tool), or None."""
        points = pybullet.getContactPoints(
            bodyA=self.robot.body, linkIndexA=self.robot.tool_link, physicsClientId=self.cid
        )
        for point in points:
            if point[2] != self.robot.body and point[8] <= SUCTION_TOUCH_DISTANCE_M:
                return int(point[2])
        return None

    def activate(self, body: int | None = None) -> int | None:
        """Grip ``body`` (default: whatever the cup touches); the gripped body, or None."""
        if self.constraint is not None:
            return self.held
        target = self.touching() if body is None else body
        if target is None or target not in self.world.blocks:
            return None
        tip = self.robot.tip_com_pose()
        block = self.world.pose(target)
        grip = np.linalg.inv(tip) @ block
        self.constraint = pybullet.createConstraint(
            parentBodyUniqueId=self.robot.body,
            parentLinkIndex=self.robot.tip_link,
            childBodyUniqueId=target,
            childLinkIndex=-1,
            jointType=pybullet.JOINT_FIXED,
            jointAxis=(0.0, 0.0, 0.0),
            parentFramePosition=grip[:3, 3].tolist(),
            childFramePosition=(0.0, 0.0, 0.0),
            parentFrameOrientation=matrix_to_quat(grip[:3, :3]),
            childFrameOrientation=(0.0, 0.0, 0.0, 1.0),
            physicsClientId=self.cid,
        )
        pybullet.changeConstraint(
            self.constraint, maxForce=SUCTION_MAX_FORCE_N, physicsClientId=self.cid
        )
        # the cup and the held block would otherwise fight the constraint through contacts
        for link in (self.robot.tool_link, self.robot.tip_link):
            pybullet.setCollisionFilterPair(
                self.robot.body, target, link, -1, 0, physicsClientId=self.cid
            )
        self.held = target
        self.grip = grip
        return target

    def release(self) -> None:
        if self.constraint is not None:
            pybullet.removeConstraint(self.constraint, physicsClientId=self.cid)
        if self.held is not None:
            for link in (self.robot.tool_link, self.robot.tip_link):
                pybullet.setCollisionFilterPair(
                    self.robot.body, self.held, link, -1, 1, physicsClientId=self.cid
                )
        self.constraint = None
        self.held = None
        self.grip = None

    def held_offset(self) -> np.ndarray | None:
        """Measured pose of the held block in the tip frame."""
        if self.held is None:
            return None
        relative: np.ndarray = np.linalg.inv(self.robot.tip_com_pose()) @ self.world.pose(self.held)
        return relative

    def check_grasp(self, tol_m: float = GRASP_SLIP_TOL_M) -> bool:
        """The block is still gripped where it was gripped."""
        offset = self.held_offset()
        if offset is None or self.grip is None:
            return False
        return bool(np.linalg.norm(offset[:3, 3] - self.grip[:3, 3]) <= tol_m)
