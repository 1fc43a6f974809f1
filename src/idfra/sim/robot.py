"""The UR5e in a World: fixed base at the origin, joints by name, Cartesian motion with budgets.

Every motion is a straight line of the tip (or of a frame rigidly attached to it, such as a
held block) in Cartesian space, with a minimum-jerk time law, turned into joint targets by
the analytic IK (each waypoint verified by FK) before anything moves, then tracked with joint
position control. A motion ends ``REACHED``, ``STOPPED`` (its stop condition fired), or fails:
``IK_FAILED`` (nothing moved) or ``TIMEOUT`` (its step budget ran out): never a hang.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from enum import StrEnum
from typing import Protocol

import numpy as np

from idfra.bullet import pybullet
from idfra.config import MOTION, MOTION_LIMITS, UR5E_JOINT_EFFORT_NM, MotionLimits, MotionParams
from idfra.rotvec import matrix_to_rotvec, rotvecs_to_matrices
from idfra.sim import kinematics
from idfra.sim.timing import TimedPath, time_parameterise
from idfra.sim.urdf import ASSET_PATH, JOINT_NAMES
from idfra.sim.world import World, pose_matrix, quat_to_matrix

TIP_LINK = "suction_tip"
TOOL_LINK = "suction_tool"
# Tip pose of the home configuration: above the table centre, cup down, tool x along world x.
HOME_TIP = np.array(
    [[1.0, 0.0, 0.0, 0.0], [0.0, -1.0, 0.0, -0.4], [0.0, 0.0, -1.0, 0.3], [0.0, 0.0, 0.0, 1.0]]
)
# Elbow up, wrist inboard of the tip (the branch that reaches the whole table).
HOME_SEED = np.array([-1.231, -1.306, -1.971, -1.435, 1.571, -2.802])


class Guard(Protocol):
    """Whatever watches the arm for a protective stop: ``tripped`` says why it stopped."""

    tripped: str | None


class MotionStatus(StrEnum):
    REACHED = "reached"
    STOPPED = "stopped"
    IK_FAILED = "ik_failed"
    TIMEOUT = "timeout"
    PROTECTIVE_STOP = "protective_stop"  # the safety limit tripped: the arm holds still

    @property
    def ok(self) -> bool:
        return self in (MotionStatus.REACHED, MotionStatus.STOPPED)


@dataclass(frozen=True)
class MotionOutcome:
    status: MotionStatus
    steps: int
    position_error_m: float = 0.0
    orientation_error_rad: float = 0.0
    detail: str = ""


@dataclass(frozen=True)
class MotionRecord:
    """One entry of the arm's log: a motion's joint waypoints as executed (a motion that
    stopped early ends where it stopped), or a switch of the suction cup (``suction`` "on"
    or "off", ``joints`` the one configuration it happened in, ``body`` the block)."""

    joints: np.ndarray  # (N, 6)
    suction: str | None = None
    body: int | None = None


def down_orientation(yaw: float) -> np.ndarray:
    """Tip orientation with the cup facing down and tool x at ``yaw`` from world x."""
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, s, 0.0], [s, -c, 0.0], [0.0, 0.0, -1.0]])


def tool_yaw(rotation: np.ndarray) -> float:
    """Yaw of the tool's x axis projected on the table."""
    return math.atan2(rotation[1, 0], rotation[0, 0])


def resample(timed: TimedPath, period: float) -> np.ndarray:
    """Joint targets every ``period`` seconds along a timed path, ending on its last point."""
    count = max(1, math.ceil(timed.duration_s / period - 1e-9))
    at = np.minimum(period * np.arange(1, count + 1), timed.duration_s)
    out = np.empty((count, timed.joints.shape[1]))
    for j in range(timed.joints.shape[1]):
        out[:, j] = np.interp(at, timed.times_s, timed.joints[:, j])
    return out


def _min_jerk(n: int) -> np.ndarray:
    t = np.linspace(0.0, 1.0, n + 1)[1:]
    return 10 * t**3 - 15 * t**4 + 6 * t**5


class UR5e:
    """The arm, loaded fixed at the world origin, driven by joint position control."""

    def __init__(
        self, world: World, motion: MotionParams = MOTION, limits: MotionLimits = MOTION_LIMITS
    ) -> None:
        """Args:
        limits: joint speeds and accelerations and the tool speed every motion keeps to.
        """
        self.world = world
        self.motion = motion
        self.limits = limits
        # what the arm did: peaks measured in the simulation, and the time its motions take
        self.peak_joint_speed = np.zeros(6)
        self.peak_tcp_speed = 0.0
        self.robot_seconds = 0.0
        self.cid = world.cid
        self.body = world.client.loadURDF(
            str(ASSET_PATH),
            basePosition=(0.0, 0.0, 0.0),
            useFixedBase=True,
            flags=pybullet.URDF_USE_INERTIA_FROM_FILE,
        )
        names = {}
        for j in range(world.client.getNumJoints(self.body)):
            info = world.client.getJointInfo(self.body, j)
            names[info[1].decode()] = j
            names[info[12].decode()] = j
        self.joints = [names[n] for n in JOINT_NAMES]
        self.tip_link = names[TIP_LINK]
        self.tool_link = names[TOOL_LINK]
        self.link_count = world.client.getNumJoints(self.body)
        self.forces = list(UR5E_JOINT_EFFORT_NM)
        self.steps_per_waypoint = motion.control_every_steps
        home = kinematics.solve_tip(HOME_TIP, HOME_SEED)
        assert home is not None, "the home pose must be reachable"
        self.home = home
        self.log: list[MotionRecord] = []
        # the safety system's verdict, read while the arm moves (``sim.protective``)
        self.guard: Guard | None = None
        self.reset(home)

    # --- state ----------------------------------------------------------------------------
    def reset(self, q: np.ndarray) -> None:
        for j, value in zip(self.joints, q, strict=True):
            pybullet.resetJointState(self.body, j, float(value), 0.0, physicsClientId=self.cid)
        self.command(q, np.zeros(6))

    def joint_positions(self) -> np.ndarray:
        states = pybullet.getJointStates(self.body, self.joints, physicsClientId=self.cid)
        return np.array([s[0] for s in states])

    def tip_pose(self) -> np.ndarray:
        """Measured tip pose (FK of the measured joints)."""
        return kinematics.forward_tip(self.joint_positions())

    def tip_com_pose(self) -> np.ndarray:
        """The tip link's frame as PyBullet sees it (its COM frame: what constraints use)."""
        state = pybullet.getLinkState(
            self.body, self.tip_link, computeForwardKinematics=True, physicsClientId=self.cid
        )
        return pose_matrix(state[0], quat_to_matrix(state[1]))

    def command(self, q: np.ndarray, qd: np.ndarray) -> None:
        m = self.motion
        pybullet.setJointMotorControlArray(
            self.body,
            self.joints,
            pybullet.POSITION_CONTROL,
            targetPositions=list(q),
            targetVelocities=list(qd),
            forces=self.forces,
            positionGains=[m.position_gain] * 6,
            velocityGains=[m.velocity_gain] * 6,
            physicsClientId=self.cid,
        )

    # --- motion ---------------------------------------------------------------------------
    def plan_line(
        self,
        target: np.ndarray,
        *,
        speed: float,
        attached: np.ndarray | None = None,
        start_q: np.ndarray | None = None,
        long_way: bool = False,
    ) -> tuple[np.ndarray, kinematics.IKResult]:
        """Joint waypoints for a straight line of the tip (or of ``tip @ attached``) to ``target``.

        Args:
            target: desired pose of the moved frame (the tip, or the attached frame).
            speed: Cartesian speed (m/s); turning is limited by ``turn_speed_rad_s``.
            attached: pose of the moved frame in the tip frame (e.g. a held block).
            long_way: turn the other way round (unwinds a wrist that is near its limit).
        """
        m = self.motion
        q0 = self.joint_positions() if start_q is None else start_q
        tip0 = kinematics.forward_tip(q0)
        offset = np.eye(4) if attached is None else attached
        inv_offset = np.linalg.inv(offset)
        start = tip0 @ offset
        distance = float(np.linalg.norm(target[:3, 3] - start[:3, 3]))
        rel = matrix_to_rotvec(start[:3, :3].T @ target[:3, :3])
        angle = float(np.linalg.norm(rel))
        if long_way and angle > 1e-9:
            rel = rel * (angle - 2.0 * math.pi) / angle
            angle = 2.0 * math.pi - angle
        duration = max(distance / speed, angle / m.turn_speed_rad_s, m.min_segment_s)
        dt_wp = self.world.params.dt * self.steps_per_waypoint
        n = max(1, math.ceil(duration / dt_wp))
        s = _min_jerk(n)
        poses = np.zeros((n, 4, 4))
        poses[:, :3, :3] = start[:3, :3] @ rotvecs_to_matrices(s[:, None] * rel)
        poses[:, :3, 3] = start[:3, 3] + s[:, None] * (target[:3, 3] - start[:3, 3])
        poses[:, 3, 3] = 1.0
        tips = poses @ inv_offset
        result = kinematics.solve_tip_path(tips, q0)
        return tips, result

    def move_line(
        self,
        target: np.ndarray,
        *,
        speed: float | None = None,
        attached: np.ndarray | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> MotionOutcome:
        """Move the tip (or ``tip @ attached``) along a straight line to ``target``."""
        m = self.motion
        speed = m.transit_speed_m_s if speed is None else speed
        tips, ik = self.plan_line(target, speed=speed, attached=attached)
        if not ik.all_ok:
            tips, ik = self.plan_line(target, speed=speed, attached=attached, long_way=True)
        if not ik.all_ok:
            bad = int(np.argmin(ik.ok))
            return MotionOutcome(
                MotionStatus.IK_FAILED,
                0,
                float(ik.position_error_m[bad]),
                float(ik.orientation_error_rad[bad]),
                detail=f"no verified IK solution at {np.round(tips[bad, :3, 3], 4).tolist()}",
            )
        return self.follow(ik.joints, tips[-1], stop=stop)

    def follow(
        self, joints: np.ndarray, final_tip: np.ndarray, *, stop: Callable[[], bool] | None = None
    ) -> MotionOutcome:
        """Track joint waypoints, timed within the arm's limits, then hold the last until the
        tip arrives (step budget)."""
        m = self.motion
        k = self.steps_per_waypoint
        dt_wp = self.world.params.dt * k
        if self.stopped():
            return self._protective_stop(0)
        previous = self.joint_positions()
        path = np.vstack([previous, joints])
        tips = kinematics.forward_tip(path)[:, :3, 3]
        # never faster than planned (one waypoint per control period), and within limits
        timed = time_parameterise(path, tips, self.limits, min_segment_s=dt_wp)
        self.robot_seconds += timed.duration_s
        commands = resample(timed, dt_wp)
        start_steps = self.world.steps
        measured: list[np.ndarray | list[float]] = [previous]
        try:
            for i, q in enumerate(commands):
                self.command(q, (q - previous) / dt_wp)
                previous = q
                for _ in range(k):
                    self.world.step(1)
                    if self.stopped():
                        self.log.append(MotionRecord(np.array(commands[: i + 1])))
                        return self._protective_stop(self.world.steps - start_steps)
                    if stop is not None and stop():
                        self.hold()
                        self.log.append(MotionRecord(np.array(commands[: i + 1])))
                        return MotionOutcome(MotionStatus.STOPPED, self.world.steps - start_steps)
                measured.append(self._measure_speed())
        finally:
            self._measure_tcp(np.asarray(measured), dt_wp)
        self.log.append(MotionRecord(np.array(commands)))
        self.command(joints[-1], np.zeros(6))
        budget = round(m.converge_budget_s / self.world.params.dt)
        pos_err = rot_err = math.inf
        for i in range(budget + 1):
            if i % 4 == 0:
                tip = self.tip_pose()
                pos_err = float(np.linalg.norm(tip[:3, 3] - final_tip[:3, 3]))
                rot_err = float(kinematics.rotation_angle(tip[:3, :3], final_tip[:3, :3]))
                if pos_err <= m.converge_tol_m and rot_err <= m.converge_tol_rad:
                    return MotionOutcome(
                        MotionStatus.REACHED, self.world.steps - start_steps, pos_err, rot_err
                    )
            if i == budget:
                break
            self.world.step(1)
            if self.stopped():
                return self._protective_stop(self.world.steps - start_steps)
            if stop is not None and stop():
                self.hold()
                return MotionOutcome(MotionStatus.STOPPED, self.world.steps - start_steps)
        return MotionOutcome(
            MotionStatus.TIMEOUT,
            self.world.steps - start_steps,
            pos_err,
            rot_err,
            detail=f"tip still {pos_err * 1000:.1f} mm / {math.degrees(rot_err):.1f}° off",
        )

    def stopped(self) -> bool:
        """Has the protective stop tripped?"""
        return self.guard is not None and self.guard.tripped is not None

    def _protective_stop(self, steps: int) -> MotionOutcome:
        self.hold()
        why = self.guard.tripped if self.guard is not None else None
        return MotionOutcome(MotionStatus.PROTECTIVE_STOP, steps, detail=why or "")

    def _measure_speed(self) -> list[float]:
        """The measured joint positions; the peak joint speeds updated (once a waypoint:
        plain floats)."""
        states = pybullet.getJointStates(self.body, self.joints, physicsClientId=self.cid)
        peak = self.peak_joint_speed
        for j, state in enumerate(states):
            speed = abs(state[1])
            if speed > peak[j]:
                peak[j] = speed
        return [state[0] for state in states]

    def _measure_tcp(self, measured: np.ndarray, dt: float) -> None:
        if len(measured) < 2:
            return
        tips = kinematics.forward_tip(measured)[:, :3, 3]
        speed = np.linalg.norm(np.diff(tips, axis=0), axis=1) / dt
        self.peak_tcp_speed = max(self.peak_tcp_speed, float(speed.max()))

    def move_joints(self, q_target: np.ndarray, *, speed_rad_s: float = 1.5) -> MotionOutcome:
        """Joint-space move (minimum jerk) to a configuration: for branch changes in the air."""
        m = self.motion
        q0 = self.joint_positions()
        span = float(np.max(np.abs(q_target - q0)))
        duration = max(span / speed_rad_s, m.min_segment_s)
        dt_wp = self.world.params.dt * self.steps_per_waypoint
        n = max(1, math.ceil(duration / dt_wp))
        s = _min_jerk(n)
        joints = q0 + s[:, None] * (q_target - q0)
        return self.follow(joints, kinematics.forward_tip(q_target))

    def clearance(self, q: np.ndarray, bodies: list[int], within: float = 0.1) -> float:
        """Smallest distance (m, up to ``within``) from the arm at ``q`` to ``bodies``.

        The arm is put at ``q`` for the query only, and put back exactly (positions and
        velocities) before anything steps: nothing moves in the simulation.
        """
        cid = self.cid
        saved = pybullet.getJointStates(self.body, self.joints, physicsClientId=cid)
        try:
            for j, value in zip(self.joints, q, strict=True):
                pybullet.resetJointState(self.body, j, float(value), 0.0, physicsClientId=cid)
            best = within
            for other in bodies:
                for point in pybullet.getClosestPoints(
                    self.body, other, within, physicsClientId=cid
                ):
                    best = min(best, float(point[8]))
            return best
        finally:
            for j, state in zip(self.joints, saved, strict=True):
                pybullet.resetJointState(self.body, j, state[0], state[1], physicsClientId=cid)

    def hold(self) -> None:
        """Stop where the arm is now."""
        self.command(self.joint_positions(), np.zeros(6))
