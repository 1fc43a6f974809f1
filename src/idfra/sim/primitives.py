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
from idfra.config import (
    MOTION,
    PATH_CLEARANCE_M,
    PATH_DESCENT_TOL_M,
    PATH_MAX_RAISES,
    PATH_RAISE_STEP_M,
    SUCTION_TOUCH_DISTANCE_M,
    MotionParams,
)
from idfra.outcome import Event
from idfra.sim.belief import PoseBelief
from idfra.sim.clearpath import Hit, PathCheck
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
    # how the arm sees a block's pose (a camera's reading); the true pose when None
    perceive: Callable[[int], np.ndarray] | None = None

    # where the robot believes the held block sits in the tip frame (None: it measures it)
    grip_belief: np.ndarray | None = None
    seen: dict[int, np.ndarray] = field(default_factory=dict)
    stop_logged: bool = False  # the protective stop is in the log
    # checks each transit and descent against what stands first (None: the paper's arm)
    paths: PathCheck | None = None
    detours = 0  # transits raised above a blocked straight line
    picked_from: dict[int, np.ndarray] = field(default_factory=dict)  # body -> pose at pick
    # the closed-loop robot's fused reads (None: each read stands alone, the paper's robot)
    belief: PoseBelief | None = None
    held_reads = 0  # the reads the held block's grip is known by

    def perceived_pose(self, body: int) -> np.ndarray:
        """The block's pose as the robot reads it (with perception noise, if any), fused
        with its earlier reads when the robot keeps a ``belief``."""
        if self.perceive is None:
            return self.world.pose(body)
        self.seen[body] = self.perceive(body) if self.belief is None else self.belief.observe(body)
        return self.seen[body]

    def believed_grip(self) -> np.ndarray | None:
        """The held block's pose in the tip frame as the robot believes it: measured in the
        simulation, or, with perception noise, from the pose it read before the grasp."""
        if self.grip_belief is not None and self.suction.held is not None:
            return self.grip_belief
        return self.suction.held_offset()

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
        self._log_failure(outcome, block, what)
        return outcome

    def _log_failure(self, outcome: MotionOutcome, block: int | None, what: str) -> None:
        if outcome.status is MotionStatus.PROTECTIVE_STOP:
            if not self.stop_logged:  # the motion it stopped; later ones are refused
                self.event("protective_stop", block, f"{what}: {outcome.detail}")
                self.stop_logged = True
        elif outcome.status is MotionStatus.IK_FAILED:
            self.event("ik_failed", block, f"{what}: {outcome.detail}")
        elif outcome.status is MotionStatus.TIMEOUT:
            self.event("timeout", block, f"{what}: {outcome.detail}")

    def joints(self, q: np.ndarray, block: int | None, what: str) -> bool:
        """Move to joint positions ``q``; log a timeout."""
        outcome = self.robot.move_joints(q)
        self._log_failure(outcome, block, what)
        return outcome.status.ok

    # --- clear paths --------------------------------------------------------------------
    def obstacles(self, *exclude: int | None) -> list[int]:
        """The table and every block but ``exclude``."""
        return [self.world.table] + [b for b in self.world.blocks if b not in exclude]

    def _legs_hit(
        self,
        legs: list[np.ndarray],
        attached: np.ndarray | None,
        held: int | None,
        obstacles: list[int],
        min_distance_m: float,
    ) -> Hit | str | None:
        """The first hit along ``legs`` (straight lines, one after the other), a reason when
        a leg has no IK solution, or None when all of them are clear."""
        assert self.paths is not None
        q = self.robot.joint_positions()
        speed = self.motion.transit_speed_m_s
        for leg in legs:
            _, ik = self.robot.plan_line(leg, speed=speed, attached=attached, start_q=q)
            if not ik.all_ok:
                _, ik = self.robot.plan_line(
                    leg, speed=speed, attached=attached, start_q=q, long_way=True
                )
            if not ik.all_ok:
                return f"no IK solution towards {np.round(leg[:3, 3], 3).tolist()}"
            hit = self.paths.first_hit(
                ik.joints, obstacles, min_distance_m=min_distance_m, held=held, grip=attached
            )
            if hit is not None:
                return hit
            q = ik.joints[-1]
        return None

    def _no_clear_path(self, block: int | None, what: str, why: Hit | str) -> None:
        if isinstance(why, Hit):
            name = "the table" if why.obstacle == self.world.table else f"body {why.obstacle}"
            where = ", ".join(f"{v:.3f}" for v in why.at)
            why = (
                f"{why.what} would come {1000 * why.distance_m:.1f} mm from {name} "
                f"(tip at {where} m)"
            )
        self.event("no_clear_path", block, f"{what}: {why}")

    def transit(
        self,
        target: np.ndarray,
        block: int | None,
        what: str,
        *,
        attached: np.ndarray | None = None,
        held: int | None = None,
        exclude: tuple[int, ...] = (),
    ) -> MotionOutcome | None:
        """Move to ``target`` along a clear path: straight if that keeps the clearance, else
        up, across and down at up to ``PATH_MAX_RAISES`` heights. None (logged
        ``no_clear_path``) when every one of them is blocked: the arm has not moved."""
        if self.paths is None:
            return self.line(target, block, what, attached=attached)
        obstacles = self.obstacles(held, *exclude)
        start = self.robot.tip_pose() @ (np.eye(4) if attached is None else attached)
        candidates = [[target]]
        for k in range(1, PATH_MAX_RAISES + 1):
            z = max(start[2, 3], target[2, 3]) + k * PATH_RAISE_STEP_M
            up, across = start.copy(), target.copy()
            up[2, 3] = across[2, 3] = z
            candidates.append([up, across, target])
        first: Hit | str | None = None
        for legs in candidates:
            why = self._legs_hit(legs, attached, held, obstacles, PATH_CLEARANCE_M)
            if isinstance(why, str) and len(legs) == 1:
                # the target itself is out of reach: the motion fails as it always has
                return self.line(target, block, what, attached=attached)
            if why is None:
                self.detours += len(legs) > 1
                outcome = None
                for leg in legs:
                    outcome = self.line(leg, block, what, attached=attached)
                    if not outcome.status.ok:
                        break
                return outcome
            first = why if first is None else first
        assert first is not None
        self._no_clear_path(block, what, first)
        return None

    def column_clear(
        self, legs: list[np.ndarray], block: int, what: str, attached: np.ndarray, held: int
    ) -> bool:
        """Does the held block come straight down through ``legs`` without passing through
        anything? Logs ``no_clear_path`` when it would not."""
        if self.paths is None:
            return True
        why = self._legs_hit(legs, attached, held, self.obstacles(held), -PATH_DESCENT_TOL_M)
        if why is None:
            return True
        self._no_clear_path(block, what, why)
        return False

    def put_back(self, index: int, body: int) -> None:
        """Lower the held block back where it was picked from (a place that has no clear way
        down), and let go of it."""
        grip = self.believed_grip()
        start = self.picked_from.get(body)
        if grip is None or start is None:
            self.drop_held()
            return
        above = start.copy()
        above[2, 3] = self.world.pose(body)[2, 3]
        back = self.transit(
            above, index, "carry back to where it was picked", attached=grip, held=body
        )
        if back is not None and back.status.ok:
            final = start.copy()
            final[2, 3] += self.motion.release_gap_m
            self.lower_and_release(final, index, body, grip, "put it back", carry=True)
        self.drop_held()
        self.rise_to_transit(index, None)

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
        """The centre of the block's upward face (world, m), as the robot sees it."""
        pose = self.perceived_pose(body)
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

    def lost_grip(self, block: int) -> bool:
        """Did the cup let go of the block under load? Logged once as ``dropped``."""
        if self.suction.dropped is None:
            return False
        self.event("dropped", block, self.suction.dropped)
        self.suction.dropped = None
        return True

    def drop_held(self) -> None:
        """Let go of whatever the cup holds, at once (after a failed step)."""
        if self.suction.held is not None:
            self.suction.release()

    def lower_and_release(
        self,
        target: np.ndarray,
        block: int,
        body: int,
        grip: np.ndarray,
        what: str,
        *,
        carry: bool = False,
    ) -> MotionOutcome:
        """Lower the held ``body`` slowly towards ``target`` (its pose) until it rests on
        something, then release it. The outcome says whether the lowering ended well.

        Args:
            carry: the block is set down as it is held, so the robot's belief of its pose
                goes with it (where the arm holds it, by the grip it believes).
        """
        outcome = self.line(
            target,
            block,
            what,
            speed=self.motion.touch_speed_m_s,
            attached=grip,
            stop=lambda: self.support_touch(body),
        )
        if carry and self.belief is not None and outcome.status.ok:
            self.belief.carried(body, self.robot.tip_com_pose() @ grip, self.held_reads)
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
            moved = self.transit(above, index, "move above the block", exclude=(body,))
            if moved is None or not moved.status.ok:
                return False
            hover = pose_matrix(top + Z * m.hover_m, down)
            if not self.line(hover, index, "hover above the block").status.ok:
                return False
            touch = pose_matrix(top - Z * m.approach_overshoot_m, down)
            outcome = self.line(
                touch,
                index,
                "descend to the block",
                speed=m.touch_speed_m_s,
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
            if self.suction.activate(body) is None:
                why = self.suction.refused or "the cup did not seal"
                self.event("pick_failed", index, f"attempt {attempt + 1}: {why}")
                self.line(hover, index, "back to hover")
                continue
            self.picked_from[body] = self.seen.get(body, self.world.pose(body)).copy()
            self.held_reads = 0 if self.belief is None else self.belief.lift(body)
            self.grip_belief = None
            if self.perceive is not None and body in self.seen:
                self.grip_belief = np.linalg.inv(self.robot.tip_com_pose()) @ self.seen[body]
            lift = self.robot.tip_pose()
            lift[2, 3] += m.lift_check_m
            self.line(lift, index, "lift check", speed=m.approach_speed_m_s)
            if self.lost_grip(index) or not self.suction.check_grasp():
                self.event("pick_failed", index, f"attempt {attempt + 1}: the block was not held")
                self.suction.release()
                continue
            return self.rise_to_transit(index, body) and not self.lost_grip(index)
        return False

    def place(self, task: BlockTask, body: int) -> bool:
        """Carry above the structure, hover, descend until supported, release, retreat."""
        assert task.target is not None and task.spec is not None
        m = self.motion
        grip = self.believed_grip()
        assert grip is not None
        tip_now = self.robot.tip_pose()
        rot = place_orientation(task.spec, task.target[:3, :3], tip_now[:3, :3], grip)
        if rot is None:
            self.event("place_failed", task.index, "the block is held on the wrong face")
            rot = task.target[:3, :3]
        goal = pose_matrix(task.target[:3, 3], rot)
        block_now = self.world.pose(body)
        carry = pose_matrix([goal[0, 3], goal[1, 3], block_now[2, 3]], rot)
        carried = self.transit(
            carry, task.index, "carry above the target", attached=grip, held=body
        )
        if carried is None:
            self.put_back(task.index, body)
            return False
        if self.lost_grip(task.index) or not carried.status.ok:
            return False
        hover = goal.copy()
        hover[2, 3] += m.hover_m
        final = goal.copy()
        final[2, 3] += m.release_gap_m
        if not self.column_clear([hover, final], task.index, "lower onto the target", grip, body):
            self.put_back(task.index, body)
            return False
        hovered = self.line(hover, task.index, "hover above the target", attached=grip)
        if self.lost_grip(task.index) or not hovered.status.ok:
            return False
        outcome = self.lower_and_release(
            final, task.index, body, grip, "lower onto the target", carry=True
        )
        if self.lost_grip(task.index):
            return False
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
