"""Is a planned motion clear of what stands? The arm's and the held block's swept path.

A motion is checked before it runs, at its IK waypoints every ``PATH_CHECK_STEP_M`` of the
tip's travel (and at its end): the arm is put at each waypoint and the held block where the
cup would carry it, PyBullet's closest points to every obstacle are read, and everything is
put back exactly (positions and velocities) before the simulation steps again: nothing moves.
A transit must keep ``PATH_CLEARANCE_M`` from every obstacle; a descent straight down onto a
target only must not pass through anything (a neighbour beside the column may touch it).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from idfra.bullet import pybullet
from idfra.config import PATH_CHECK_STEP_M
from idfra.sim import kinematics
from idfra.sim.robot import UR5e
from idfra.sim.world import World, matrix_to_quat


@dataclass(frozen=True)
class Hit:
    """The first waypoint of a motion that comes too close to an obstacle."""

    what: str  # "the arm" or "the held block"
    obstacle: int  # body id
    distance_m: float  # negative: interpenetration
    at: tuple[float, float, float]  # the tip at that waypoint (world, m)


class PathCheck:
    """Checks planned joint paths of one arm against bodies of its world."""

    def __init__(self, world: World, robot: UR5e) -> None:
        self.world = world
        self.robot = robot
        self.queries = 0  # closest-point queries made (for the figures)

    def first_hit(
        self,
        joints: np.ndarray,
        obstacles: list[int],
        *,
        min_distance_m: float,
        held: int | None = None,
        grip: np.ndarray | None = None,
    ) -> Hit | None:
        """The first waypoint of ``joints`` (N, 6) where the arm, or ``held`` carried at
        ``grip`` (its pose in the tip link's COM frame), comes closer than ``min_distance_m``
        to one of ``obstacles``; None if the whole path keeps that distance."""
        if len(joints) == 0 or not obstacles:
            return None
        tips = kinematics.forward_tip(joints)[:, :3, 3]
        picks = _samples(tips, PATH_CHECK_STEP_M)
        cid = self.world.cid
        robot = self.robot
        saved = pybullet.getJointStates(robot.body, robot.joints, physicsClientId=cid)
        held_state = None
        if held is not None:
            position, orientation = pybullet.getBasePositionAndOrientation(
                held, physicsClientId=cid
            )
            velocity = pybullet.getBaseVelocity(held, physicsClientId=cid)
            held_state = (position, orientation, velocity)
        within = max(min_distance_m, 0.0) + 1e-4
        try:
            for k in picks:
                for j, value in zip(robot.joints, joints[k], strict=True):
                    pybullet.resetJointState(robot.body, j, float(value), 0.0, physicsClientId=cid)
                movers: list[tuple[str, int]] = [("the arm", robot.body)]
                if held is not None and grip is not None:
                    pose = robot.tip_com_pose() @ grip
                    pybullet.resetBasePositionAndOrientation(
                        held,
                        pose[:3, 3].tolist(),
                        matrix_to_quat(pose[:3, :3]),
                        physicsClientId=cid,
                    )
                    movers.append(("the held block", held))
                for what, body in movers:
                    for other in obstacles:
                        self.queries += 1
                        points = pybullet.getClosestPoints(body, other, within, physicsClientId=cid)
                        for point in points:
                            if point[8] < min_distance_m:
                                at = tips[k]
                                return Hit(what, other, float(point[8]), (at[0], at[1], at[2]))
            return None
        finally:
            for j, state in zip(robot.joints, saved, strict=True):
                pybullet.resetJointState(robot.body, j, state[0], state[1], physicsClientId=cid)
            if held is not None and held_state is not None:
                position, orientation, velocity = held_state
                pybullet.resetBasePositionAndOrientation(
                    held, position, orientation, physicsClientId=cid
                )
                pybullet.resetBaseVelocity(held, velocity[0], velocity[1], physicsClientId=cid)


def _samples(tips: np.ndarray, step_m: float) -> list[int]:
    """Waypoint indices about ``step_m`` of tip travel apart, the last always included."""
    travel = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(tips, axis=0), axis=1))])
    count = max(1, math.ceil(float(travel[-1]) / step_m))
    marks = np.linspace(0.0, float(travel[-1]), count + 1)
    picks = sorted({int(np.searchsorted(travel, m)) for m in marks} | {len(tips) - 1})
    return [min(p, len(tips) - 1) for p in picks]
