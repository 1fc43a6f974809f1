"""Pick and place: the arm's motions, the suction grasp, and the one lower-and-release.

Every arm motion of a build goes through ``Arm.line`` (Cartesian) or ``Arm.joints`` (joint
space), so a failure is logged once, with what the arm was doing, and a timing model can
wrap the motions in one place. A pick hovers, descends until the cup touches, attaches,
checks the grasp and rises to transit height; a place carries the block above the
structure, hovers, lowers it until it is supported (``lower_and_release``) and retreats.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from idfra.bullet import pybullet
from idfra.config import MOTION, SUCTION_TOUCH_DISTANCE_M, MotionParams
from idfra.outcome import Event
from idfra.sim.robot import MotionOutcome, MotionStatus, UR5e, down_orientation, tool_yaw
from idfra.sim.suction import Suction
from idfra.sim.symmetry import Z, place_orientation
from idfra.sim.tasks import BlockTask
from idfra.sim.world import World, pose_matrix

PARK_TIP = np.array([0.3, -0.05, 0.35])  # beside the robot, out of the cameras' way
RELEASE_PAUSE_S = 0.05  # after a release, before the cup moves away
SUPPORT_NORMAL_MIN_Z = 0.7  # a contact normal this vertical means the block rests on it


@dataclass
class Arm:
    """The UR5e and its suction cup in one world, and the log of what went wrong."""

    world: World
    robot: UR5e
    suction: Suction
    motion: MotionParams = MOTION
    events: list[Event] = field(default_factory=list)

    # --- the log and the two ways to move ---------------------------------------------
    def event(self, kind: str, block: int | None, detail: str = "") -> None:
        self.events.append(
            Event(type=kind, block=block, sim_time=round(self.world.sim_seconds, 3), detail=detail)
        )

    def line(
        self,
        target: np.ndarray,
        block: int | None,
        what: str,
        *,
        speed: float | None = None,
        attached: np.ndarray | None = None,
        stop: Callable[[], bool] | None = None,
    ) -> MotionOutcome:
        """Move the tip in a straight line to ``target``; log an IK failure or a timeout."""
        outcome = self.robot.move_line(target, speed=speed, attached=attached, stop=stop)
        if outcome.status is MotionStatus.IK_FAILED:
            self.event("ik_failed", block, f"{what}: {outcome.detail}")
        elif outcome.status is MotionStatus.TIMEOUT:
            self.event("timeout", block, f"{what}: {outcome.detail}")
        return outcome

    def joints(self, q: np.ndarray, block: int | None, what: str) -> bool:
        """Move to joint positions ``q``; log a timeout."""
        outcome = self.robot.move_joints(q)
        if outcome.status is MotionStatus.TIMEOUT:
            self.event("timeout", block, f"{what}: {outcome.detail}")
        return outcome.status.ok

    # --- heights and contacts ---------------------------------------------------------
    def support_touch(self, body: int) -> bool:
        """The held block rests on something below it (a contact with a vertical normal)."""
        for point in pybullet.getContactPoints(bodyA=body, physicsClientId=self.world.cid):
            if point[2] == self.robot.body or point[8] > SUCTION_TOUCH_DISTANCE_M:
                continue
            if abs(point[7][2]) > SUPPORT_NORMAL_MIN_Z:
                return True
        return False

    def transit_tip_z(self, held: int | None) -> float:
        """The tip height at which the arm (and ``held``) clears everything on the table."""
        depth = 0.0
        if held is not None:
            depth = self.robot.tip_pose()[2, 3] - float(self.world.corners(held)[:, 2].min())
        exclude = [] if held is None else [held]
        top = self.world.highest_top(exclude)
        return max(self.motion.min_transit_z_m, top + self.motion.clearance_m + depth)

    def rise_to_transit(self, block: int | None, held: int | None) -> bool:
        tip = self.robot.tip_pose()
        z = self.transit_tip_z(held)
        if tip[2, 3] >= z - 1e-3:
            return True
        target = tip.copy()
        target[2, 3] = z
        return self.line(target, block, "rise to transit height").status.ok

    def top_point(self, body: int) -> np.ndarray:
        """The centre of the block's upward face (world, m)."""
        pose = self.world.pose(body)
        rot = pose[:3, :3]
        axis = int(np.argmax(np.abs(rot[2, :])))
        sign = 1.0 if rot[2, axis] > 0 else -1.0
        half = self.world.blocks[body].half_extents[axis]
        point: np.ndarray = pose[:3, 3] + sign * rot[:, axis] * half
        return point

    # --- grasp and release ------------------------------------------------------------
    def release(self) -> None:
        """Let go of the held block and give it a moment to settle before the cup moves."""
        self.suction.release()
        self.world.step(round(RELEASE_PAUSE_S / self.world.params.dt))

    def drop_held(self) -> None:
        """Let go of whatever the cup holds, at once (after a failed step)."""
        if self.suction.held is not None:
            self.suction.release()

    def lower_and_release(
        self, target: np.ndarray, block: int, body: int, grip: np.ndarray, what: str
    ) -> MotionOutcome:
        """Lower the held ``body`` slowly towards ``target`` (its pose) until it rests on
        something, then release it. The outcome says whether the lowering ended well."""
        outcome = self.line(
            target,
            block,
            what,
            speed=self.motion.approach_speed_m_s,
            attached=grip,
            stop=lambda: self.support_touch(body),
        )
        self.release()
        return outcome

    # --- the primitives ---------------------------------------------------------------
    def pick(self, index: int, body: int, grasp_yaw: float | None = None) -> bool:
        """Hover, descend until the cup touches, attach, check the grasp, rise to transit."""
        m = self.motion
        for attempt in range(m.max_pick_attempts):
            if not self.rise_to_transit(index, None):
                return False
            top = self.top_point(body)
            yaw = tool_yaw(self.robot.tip_pose()[:3, :3]) if grasp_yaw is None else grasp_yaw
            down = down_orientation(yaw)
            transit_z = self.transit_tip_z(None)
            above = pose_matrix([top[0], top[1], transit_z], down)
            if not self.line(above, index, "move above the block").status.ok:
                return False
            hover = pose_matrix(top + Z * m.hover_m, down)
            if not self.line(hover, index, "hover above the block").status.ok:
                return False
            touch = pose_matrix(top - Z * m.approach_overshoot_m, down)
            outcome = self.line(
                touch,
                index,
                "descend to the block",
                speed=m.approach_speed_m_s,
                stop=lambda: self.suction.touching() is not None,
            )
            touched = self.suction.touching()
            if outcome.status is not MotionStatus.STOPPED or touched != body:
                what = "no contact" if touched is None else f"touched body {touched}, not the block"
                self.event("pick_failed", index, f"attempt {attempt + 1}: {what}")
                self.line(hover, index, "back to hover")
                continue
            pybullet.changeDynamics(
                body,
                -1,
                activationState=pybullet.ACTIVATION_STATE_WAKE_UP,
                physicsClientId=self.world.cid,
            )
            self.suction.activate(body)
            lift = self.robot.tip_pose()
            lift[2, 3] += m.lift_check_m
            self.line(lift, index, "lift check", speed=m.approach_speed_m_s)
            if not self.suction.check_grasp():
                self.event("pick_failed", index, f"attempt {attempt + 1}: the block was not held")
                self.suction.release()
                continue
            return self.rise_to_transit(index, body)
        return False

    def place(self, task: BlockTask, body: int) -> bool:
        """Carry above the structure, hover, descend until supported, release, retreat."""
        assert task.target is not None and task.spec is not None
        m = self.motion
        grip = self.suction.held_offset()
        assert grip is not None
        tip_now = self.robot.tip_pose()
        rot = place_orientation(task.spec, task.target[:3, :3], tip_now[:3, :3], grip)
        if rot is None:
            self.event("place_failed", task.index, "the block is held on the wrong face")
            rot = task.target[:3, :3]
        goal = pose_matrix(task.target[:3, 3], rot)
        block_now = self.world.pose(body)
        carry = pose_matrix([goal[0, 3], goal[1, 3], block_now[2, 3]], rot)
        if not self.line(carry, task.index, "carry above the target", attached=grip).status.ok:
            return False
        hover = goal.copy()
        hover[2, 3] += m.hover_m
        if not self.line(hover, task.index, "hover above the target", attached=grip).status.ok:
            return False
        final = goal.copy()
        final[2, 3] += m.release_gap_m
        outcome = self.lower_and_release(final, task.index, body, grip, "lower onto the target")
        retreat = self.robot.tip_pose()
        retreat[2, 3] += m.retreat_m
        self.line(retreat, task.index, "retreat", speed=m.approach_speed_m_s * 2)
        return outcome.status.ok

    def park(self) -> None:
        """Let go of anything held and move the arm beside the robot, out of the views."""
        self.drop_held()
        self.rise_to_transit(None, None)
        park = pose_matrix(PARK_TIP, down_orientation(0.0))
        park[2, 3] = max(park[2, 3], self.transit_tip_z(None))
        self.line(park, None, "park")
