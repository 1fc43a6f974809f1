"""Suction cup: attach on contact, keeping the block exactly where it is relative to the tip.

The cup is rated (``SuctionParams``): it refuses to grip a block whose weight, or whose
weight's moment about the cup, exceeds its rating, or when the cup does not lie wholly on
the face it touches (its centre closer to an edge than its radius); and while it holds, it
lets go of the block (``dropped``) once the averaged load of the grip, weight and
acceleration together, exceeds the rating: the pull along the cup's axis its rated force,
or the shear or the moment their ratings scaled by what the pull leaves of the vacuum's
hold (1 - pull / rated force). Loads while the block touches anything are not counted.

The fixed constraint's parent frame is the block's pose in the tip link's frame, measured at
the moment of attaching (PyBullet reads constraint frames in each link's *COM* frame: the
tip link's COM frame is taken from ``getLinkState``, and a block's base frame is its COM), and
the child frame is the identity: nothing jumps (the original code passed world-frame vectors
here and held blocks mirrored above the tip; reference §4.4).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from idfra.bullet import pybullet
from idfra.config import SUCTION, SUCTION_MAX_FORCE_N, SUCTION_TOUCH_DISTANCE_M, SuctionParams
from idfra.sim.robot import MotionRecord, UR5e
from idfra.sim.world import World, matrix_to_quat

GRASP_SLIP_TOL_M = 0.005  # a held block this far from where it was gripped has slipped


Vec3 = tuple[float, float, float]


def _vec(values: Sequence[float] | np.ndarray) -> Vec3:
    return (float(values[0]), float(values[1]), float(values[2]))


def _norm(x: float, y: float, z: float) -> float:
    return math.sqrt(x * x + y * y + z * z)


@dataclass(frozen=True)
class GripLoad:
    """The averaged load of a grip, split along the cup's axis (N, N m)."""

    pull: float  # along the axis, out of the cup (0 when it pushes)
    shear: float  # across the face
    moment: float
    share: float  # what the pull leaves of the vacuum's hold (more than 1 under a push)

    @classmethod
    def of(
        cls,
        force: Sequence[float] | np.ndarray,
        moment: Sequence[float] | np.ndarray,
        axis: Sequence[float] | np.ndarray,
        rated_force_n: float,
    ) -> GripLoad:
        """``force`` and ``moment`` on the block at the cup face; ``axis`` out of the cup
        (3-vectors; plain floats, as this runs every few physics steps)."""
        fx, fy, fz = _vec(force)
        ax, ay, az = _vec(axis)
        along = fx * ax + fy * ay + fz * az
        return cls(
            pull=max(0.0, -along),
            shear=_norm(fx - along * ax, fy - along * ay, fz - along * az),
            moment=_norm(*_vec(moment)),
            # a pull leaves less of the vacuum's hold for shear and moment, a push adds to it
            share=max(0.0, 1.0 + along / rated_force_n),
        )

    def exceeds(self, p: SuctionParams) -> bool:
        return (
            self.pull > p.rated_force_n
            or self.shear > p.rated_shear_n * self.share
            or self.moment > p.rated_moment_nm * self.share
        )


class LoadWindow:
    """The mean of the last ``size`` (force, moment) samples, once there are that many."""

    def __init__(self, size: int) -> None:
        self.size = size
        self._samples: deque[tuple[float, ...]] = deque()
        self._sum: tuple[float, ...] = (0.0,) * 6

    def clear(self) -> None:
        self._samples.clear()
        self._sum = (0.0,) * 6

    def add(
        self, force: Sequence[float] | np.ndarray, moment: Sequence[float] | np.ndarray
    ) -> tuple[Vec3, Vec3] | None:
        sample = (*_vec(force), *_vec(moment))
        self._samples.append(sample)
        total = tuple(a + b for a, b in zip(self._sum, sample, strict=True))
        if len(self._samples) > self.size:
            old = self._samples.popleft()
            total = tuple(a - b for a, b in zip(total, old, strict=True))
        self._sum = total
        if len(self._samples) < self.size:
            return None
        f = [v / self.size for v in total]
        return (f[0], f[1], f[2]), (f[3], f[4], f[5])


class Suction:
    """The cup at the robot's ``suction_tip``."""

    def __init__(self, world: World, robot: UR5e, params: SuctionParams = SUCTION) -> None:
        self.world = world
        self.robot = robot
        self.params = params
        self.cid = world.cid
        self.constraint: int | None = None
        self.held: int | None = None
        self.grip: np.ndarray | None = None  # held body's pose in the tip frame
        self.refused: str | None = None  # why the last grip was refused
        self.dropped: str | None = None  # why the cup let go of a block, until reported
        self.peak_pull_n = 0.0
        self.peak_shear_n = 0.0
        self.peak_moment_nm = 0.0
        window = max(1, round(params.load_window_s / (params.check_every_steps * world.params.dt)))
        self._loads = LoadWindow(window)
        world.add_step_hook(params.check_every_steps, self._check_load)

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
        self.refused = self._refusal(target)
        if self.refused is not None:
            return None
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
        self._loads.clear()
        self.robot.log.append(MotionRecord(self.robot.joint_positions()[None], "on", target))
        return target

    def release(self) -> None:
        if self.held is not None:
            q = self.robot.joint_positions()[None]
            self.robot.log.append(MotionRecord(q, "off", self.held))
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

    # --- the cup's rating --------------------------------------------------------------
    def _refusal(self, body: int) -> str | None:
        """Why the cup cannot hold ``body`` as it touches it now, or None."""
        p = self.params
        pose = self.world.pose(body)
        tip = self.robot.tip_pose()
        spec = self.world.blocks[body].spec
        weight = spec.volume_m3 * self.world.params.density_kg_m3 * abs(self.world.params.gravity)
        if weight > p.rated_force_n:
            return f"the block weighs {weight:.1f} N, the cup holds {p.rated_force_n:.1f} N"
        # the touched face: the block axis most along the cup's axis
        local = pose[:3, :3].T @ (tip[:3, 3] - pose[:3, 3])
        axis = int(np.argmax(np.abs(pose[:3, :3].T @ tip[:3, 2])))
        half = np.asarray(spec.extents_m) / 2.0
        across = [k for k in range(3) if k != axis]
        offset = np.abs(local[across])
        if spec.shape.value == "cylinder" and axis == 2:
            room = half[0] - float(np.hypot(*local[across]))
        else:
            room = float(np.min(half[across] - offset))
        if room < p.cup_radius_m - 1e-4:
            return (
                f"the cup sits {1000 * float(np.hypot(*local[across])):.1f} mm off the face "
                f"centre, {1000 * (p.cup_radius_m - room):.1f} mm over the face's edge"
            )
        moment = weight * float(np.hypot(*(pose[:2, 3] - tip[:2, 3])))
        # the rule that holds a carried block, for its weight alone: the pull leaves less
        share = 1.0 - weight / p.rated_force_n
        if GripLoad(pull=weight, shear=0.0, moment=moment, share=share).exceeds(p):
            return (
                f"the weight's moment {moment:.3f} N m exceeds the "
                f"{p.rated_moment_nm * share:.3f} N m the cup holds under a {weight:.1f} N pull"
            )
        return None

    def _touches_other(self, body: int) -> bool:
        points = pybullet.getContactPoints(bodyA=body, physicsClientId=self.cid)
        return any(point[2] != self.robot.body for point in points)

    def _check_load(self, _steps: int) -> None:
        if self.constraint is None or self.held is None:
            return
        if self._touches_other(self.held):
            # resting on or pressed against something: the load is the contact's, which a
            # compliant cup gives way to; what it must hold is the block carried freely
            self._loads.clear()
            return
        cid = self.cid
        state = pybullet.getConstraintState(self.constraint, physicsClientId=cid)
        fx, fy, fz = -state[0], -state[1], -state[2]  # on the block
        # the tip link's frame (its COM sits at its origin): where it is, and its z axis
        link = pybullet.getLinkState(
            self.robot.body, self.robot.tip_link, computeForwardKinematics=True, physicsClientId=cid
        )
        (tx, ty, tz), (qx, qy, qz, qw) = link[0], link[1]
        bx, by, bz = pybullet.getBasePositionAndOrientation(self.held, physicsClientId=cid)[0]
        rx, ry, rz = bx - tx, by - ty, bz - tz
        about_cup = (  # the moment at the cup face: the constraint's, and the force's lever
            -state[3] + ry * fz - rz * fy,
            -state[4] + rz * fx - rx * fz,
            -state[5] + rx * fy - ry * fx,
        )
        mean = self._loads.add((fx, fy, fz), about_cup)
        if mean is None:
            return
        p = self.params
        axis = (2.0 * (qx * qz + qw * qy), 2.0 * (qy * qz - qw * qx), 1.0 - 2.0 * (qx**2 + qy**2))
        load = GripLoad.of(mean[0], mean[1], axis, p.rated_force_n)  # axis into the block
        self.peak_pull_n = max(self.peak_pull_n, load.pull)
        self.peak_shear_n = max(self.peak_shear_n, load.shear)
        self.peak_moment_nm = max(self.peak_moment_nm, load.moment)
        if load.exceeds(p):
            self.dropped = (
                f"the grip's load reached {load.pull:.1f} N pull, {load.shear:.1f} N shear, "
                f"{load.moment:.3f} N m (the cup holds {p.rated_force_n:.1f} N, "
                f"{p.rated_shear_n:.1f} N, {p.rated_moment_nm} N m)"
            )
            self.release()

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
