"""Pick and place: the UR5e builds an allocated plan, block by block, in plan order.

Per block (DESIGN §1, issue 3): pick from the spawn ring (hover, descend until the cup
touches, attach, check the grasp, lift); if the block must lie on another face, turn it in a
free staging spot (tilt it 90° in the air about a horizontal axis, set it down, re-grasp from
its new top; again if the first turn did not land it right); carry it above everything built
so far; place it at the planned pose (hover, descend until it touches a support or reaches
the pose, release, retreat); settle; keyframe. Afterwards the arm parks, the world settles,
and every block is compared with the plan (box symmetry and cylinder yaw do not count as
errors).
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from pydantic import BaseModel
from scipy.spatial.transform import Rotation
from shapely.geometry import LineString, Point

from idfra.blocks import BlockSet, Shape
from idfra.bullet import pybullet
from idfra.config import (
    MOTION,
    PLACE_TOL_MM,
    PLACE_TOL_RAD,
    SPAWN,
    SUCTION_TOUCH_DISTANCE_M,
    TABLE_CENTER_M,
    MotionParams,
)
from idfra.errors import SimulationError
from idfra.geometry import resolve_heights
from idfra.inventory import AXIS_ROTATIONS, allocate, yaw_matrix
from idfra.plan import AssemblyPlan
from idfra.sim.kinematics import (
    lowest_joint_z,
    rotation_angle,
    solve_tip,
    solve_tip_high,
    solve_tip_path,
)
from idfra.sim.recording import Recorder
from idfra.sim.robot import MotionOutcome, MotionStatus, UR5e, down_orientation, tool_yaw
from idfra.sim.suction import Suction
from idfra.sim.world import (
    BlockSpec,
    World,
    _table_polygon,
    build_area,
    pose_matrix,
)

Z = np.array([0.0, 0.0, 1.0])
PARK_TIP = np.array([0.3, -0.05, 0.35])  # beside the robot, out of the cameras' way
COS_AXIS_TOL = math.cos(PLACE_TOL_RAD)
# a staging spot inside the build area keeps this far from every block placed so far
STAGING_STRUCTURE_CLEARANCE_M = 0.04
STAGING_ARM_CLEARANCE_M = 0.015  # the arm turning a block keeps this far from other blocks
# after setting a block down sideways, the cup backs off this far before rising (further,
# at that height, and the wrist sweeps over the blocks between the spot and the base)
STAGING_BACK_OFF_M = 0.025
RELEASE_PAUSE_S = 0.05  # after a release, before the cup moves away
STAGING_CANDIDATES = 120  # spots tried per turn (IK and clearance first: a rejection is cheap)


# --- results ---------------------------------------------------------------------------
class Event(BaseModel):
    """Something that went wrong (or notably right) during the build."""

    type: str  # pick_failed, ik_failed, timeout, knocked_over, reorientation_failed, ...
    block: int | None = None  # plan index
    sim_time: float = 0.0
    detail: str = ""


class BlockOutcome(BaseModel):
    index: int
    name: str
    instance: str | None
    planned_mm: list[float]
    final_mm: list[float] | None
    error_mm: float | None
    orientation_error_rad: float | None
    ok: bool
    missing: bool = False
    placed: bool = False  # the robot released it at its planned pose
    moved: bool = False  # it left the pose it settled in after its placement
    fell: bool = False  # it ended turned away from its planned orientation (toppled)


class ExecutionResult(BaseModel):
    """The outcome of one build (the issue's ``execute`` JSON plus facts for the Judge)."""

    success: bool
    blocks_correct: int
    blocks_total: int
    missing_blocks: list[str]
    blocks: list[BlockOutcome]
    events: list[Event]
    sim_seconds: float
    wall_seconds: float
    keyframes: list[str]
    gif: str | None
    views: dict[str, str] = {}
    render_seconds: float = 0.0
    seed: int = 0
    spawn_sampled: bool = True  # False: the deterministic fallback layout was used

    def to_json(self) -> dict[str, Any]:
        return self.model_dump(mode="json")


# --- tasks -----------------------------------------------------------------------------
@dataclass(frozen=True)
class BlockTask:
    """One plan block as the robot sees it."""

    index: int
    name: str
    instance: str | None
    planned_mm: tuple[float, float, float]
    spec: BlockSpec | None = None  # None when missing
    target: np.ndarray | None = None  # 4x4 world pose of the block centre


def plan_to_world(x_mm: float, y_mm: float, z_mm: float) -> np.ndarray:
    return np.array(
        [x_mm / 1000.0 + TABLE_CENTER_M[0], y_mm / 1000.0 + TABLE_CENTER_M[1], z_mm / 1000.0]
    )


def tasks_from_plan(plan: AssemblyPlan, blockset: BlockSet) -> tuple[list[BlockTask], list[str]]:
    """Allocate the plan, fill heights, and turn each block into a task (plan order)."""
    resolved = resolve_heights(plan)
    allocation = allocate(resolved, blockset)
    tasks: list[BlockTask] = []
    for block, alloc in zip(resolved.blocks, allocation.blocks, strict=True):
        assert block.position.z is not None
        planned = (block.position.x, block.position.y, block.position.z)
        if alloc.missing or alloc.block_type is None:
            tasks.append(BlockTask(alloc.index, block.name, None, planned))
            continue
        bt = alloc.block_type
        spec = BlockSpec(bt.shape, tuple(e / 1000.0 for e in bt.extents_mm))  # type: ignore[arg-type]
        target = pose_matrix(plan_to_world(*planned), alloc.orientation)
        tasks.append(BlockTask(alloc.index, block.name, alloc.instance, planned, spec, target))
    return tasks, list(allocation.missing_blocks)


# --- symmetry ----------------------------------------------------------------------------
def box_symmetries(extents: tuple[float, float, float], tol: float = 1e-6) -> list[np.ndarray]:
    """Rotations S (block frame) with the box looking the same after R -> R @ S."""
    e = np.asarray(extents)
    return [s for s in AXIS_ROTATIONS if np.all(np.abs(np.abs(s) @ e - e) <= tol)]


def orientation_error(spec: BlockSpec, final: np.ndarray, target: np.ndarray) -> float:
    """Angle (rad) between final and planned orientation, up to the block's symmetry."""
    if spec.shape is Shape.CYLINDER:
        cos = abs(float(final[:, 2] @ target[:, 2]))
        return math.acos(min(1.0, cos))  # yaw-free and flip-symmetric
    return min(float(rotation_angle(final, target @ s)) for s in box_symmetries(spec.extents_m))


def _wrap(angle: float) -> float:
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


# --- the build ---------------------------------------------------------------------------
@dataclass
class _Placed:
    body: int
    pose: np.ndarray  # settled pose right after its placement
    knocked: bool = False


@dataclass
class Build:
    """One build in its own world: the robot, the suction cup, the recorder, the log."""

    tasks: list[BlockTask]
    seed: int
    out_dir: Path | None = None
    gif: bool = False
    motion: MotionParams = MOTION
    events: list[Event] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.world = World()
        self.robot = UR5e(self.world, self.motion)
        self.suction = Suction(self.world, self.robot)
        self.recorder = Recorder(self.world, self.out_dir, gif=self.gif, robot=self.robot.body)
        rng = np.random.default_rng(self.seed)
        present = [t for t in self.tasks if t.spec is not None]
        try:
            bodies, self.spawn_sampled = self.world.spawn_upright(
                [t.spec for t in present if t.spec is not None], rng
            )
        except SimulationError:
            self.world.close()  # the caller never gets a Build to close
            raise
        self.bodies = {t.index: b for t, b in zip(present, bodies, strict=True)}
        self.placed: dict[int, _Placed] = {}
        self.world.settle(max_seconds=0.5)

    def close(self) -> None:
        self.world.close()

    # --- logging and small helpers ---------------------------------------------------------
    def _event(self, kind: str, block: int | None, detail: str = "") -> None:
        self.events.append(
            Event(type=kind, block=block, sim_time=round(self.world.sim_seconds, 3), detail=detail)
        )

    def _move(
        self,
        target: np.ndarray,
        block: int | None,
        what: str,
        *,
        speed: float | None = None,
        attached: np.ndarray | None = None,
        stop: Any = None,
    ) -> MotionOutcome:
        outcome = self.robot.move_line(target, speed=speed, attached=attached, stop=stop)
        if outcome.status is MotionStatus.IK_FAILED:
            self._event("ik_failed", block, f"{what}: {outcome.detail}")
        elif outcome.status is MotionStatus.TIMEOUT:
            self._event("timeout", block, f"{what}: {outcome.detail}")
        return outcome

    def _move_joints(self, q: np.ndarray, block: int | None, what: str) -> bool:
        outcome = self.robot.move_joints(q)
        if outcome.status is MotionStatus.TIMEOUT:
            self._event("timeout", block, f"{what}: {outcome.detail}")
        return outcome.status.ok

    def _release(self) -> None:
        """Let go of the held block and give it a moment to settle before the cup moves."""
        self.suction.release()
        self.world.step(round(RELEASE_PAUSE_S / self.world.params.dt))

    def _support_touch(self, body: int) -> bool:
        """The held block rests on something below it (a contact with a vertical normal)."""
        for point in pybullet.getContactPoints(bodyA=body, physicsClientId=self.world.cid):
            if point[2] == self.robot.body or point[8] > SUCTION_TOUCH_DISTANCE_M:
                continue
            if abs(point[7][2]) > 0.7:
                return True
        return False

    def _transit_tip_z(self, held: int | None) -> float:
        depth = 0.0
        if held is not None:
            depth = self.robot.tip_pose()[2, 3] - float(self.world.corners(held)[:, 2].min())
        exclude = [] if held is None else [held]
        top = self.world.highest_top(exclude)
        return max(self.motion.min_transit_z_m, top + self.motion.clearance_m + depth)

    def _rise_to_transit(self, block: int | None, held: int | None) -> bool:
        tip = self.robot.tip_pose()
        z = self._transit_tip_z(held)
        if tip[2, 3] >= z - 1e-3:
            return True
        target = tip.copy()
        target[2, 3] = z
        return self._move(target, block, "rise to transit height").status.ok

    # --- pick ----------------------------------------------------------------------------
    def _top_point(self, body: int) -> np.ndarray:
        pose = self.world.pose(body)
        rot = pose[:3, :3]
        axis = int(np.argmax(np.abs(rot[2, :])))
        sign = 1.0 if rot[2, axis] > 0 else -1.0
        half = self.world.blocks[body].half_extents[axis]
        return pose[:3, 3] + sign * rot[:, axis] * half

    def pick(self, index: int, body: int, grasp_yaw: float | None = None) -> bool:
        """Hover, descend until the cup touches, attach, check the grasp, rise to transit."""
        m = self.motion
        for attempt in range(m.max_pick_attempts):
            if not self._rise_to_transit(index, None):
                return False
            top = self._top_point(body)
            yaw = tool_yaw(self.robot.tip_pose()[:3, :3]) if grasp_yaw is None else grasp_yaw
            down = down_orientation(yaw)
            transit_z = self._transit_tip_z(None)
            above = pose_matrix([top[0], top[1], transit_z], down)
            if not self._move(above, index, "move above the block").status.ok:
                return False
            hover = pose_matrix(top + Z * m.hover_m, down)
            if not self._move(hover, index, "hover above the block").status.ok:
                return False
            touch = pose_matrix(top - Z * m.approach_overshoot_m, down)
            outcome = self._move(
                touch,
                index,
                "descend to the block",
                speed=m.approach_speed_m_s,
                stop=lambda: self.suction.touching() is not None,
            )
            touched = self.suction.touching()
            if outcome.status is not MotionStatus.STOPPED or touched != body:
                what = "no contact" if touched is None else f"touched body {touched}, not the block"
                self._event("pick_failed", index, f"attempt {attempt + 1}: {what}")
                self._move(hover, index, "back to hover")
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
            self._move(lift, index, "lift check", speed=m.approach_speed_m_s)
            if not self.suction.check_grasp():
                self._event("pick_failed", index, f"attempt {attempt + 1}: the block was not held")
                self.suction.release()
                continue
            return self._rise_to_transit(index, body)
        return False

    # --- place ---------------------------------------------------------------------------
    def _final_orientation(self, task: BlockTask, current_tool: np.ndarray, grip: np.ndarray):
        """Planned block orientation (up to symmetry) needing the least wrist turn, tool down."""
        assert task.target is not None and task.spec is not None
        target = task.target[:3, :3]
        if task.spec.shape is Shape.CYLINDER:
            # yaw-free: keep the block's yaw as held, only its axis must be the planned one
            candidates = [target @ yaw_matrix(a) for a in np.linspace(-180.0, 180.0, 73)]
        else:
            candidates = [target @ s for s in box_symmetries(task.spec.extents_m)]
        best, best_cost = None, math.inf
        for rot in candidates:
            tool = rot @ grip[:3, :3].T
            if tool[2, 2] > -0.99:  # the tool must still point down
                continue
            cost = abs(_wrap(tool_yaw(tool) - tool_yaw(current_tool)))
            if cost < best_cost:
                best, best_cost = rot, cost
        return best

    def place(self, task: BlockTask, body: int) -> bool:
        """Carry above the structure, hover, descend until supported, release, retreat."""
        assert task.target is not None
        m = self.motion
        grip = self.suction.held_offset()
        assert grip is not None
        tip_now = self.robot.tip_pose()
        rot = self._final_orientation(task, tip_now[:3, :3], grip)
        if rot is None:
            self._event("place_failed", task.index, "the block is held on the wrong face")
            rot = task.target[:3, :3]
        goal = pose_matrix(task.target[:3, 3], rot)
        block_now = self.world.pose(body)
        carry = pose_matrix([goal[0, 3], goal[1, 3], block_now[2, 3]], rot)
        if not self._move(carry, task.index, "carry above the target", attached=grip).status.ok:
            return False
        hover = goal.copy()
        hover[2, 3] += m.hover_m
        if not self._move(hover, task.index, "hover above the target", attached=grip).status.ok:
            return False
        final = goal.copy()
        final[2, 3] += m.release_gap_m
        outcome = self._move(
            final,
            task.index,
            "lower onto the target",
            speed=m.approach_speed_m_s,
            attached=grip,
            stop=lambda: self._support_touch(body),
        )
        self._release()
        retreat = self.robot.tip_pose()
        retreat[2, 3] += m.retreat_m
        self._move(retreat, task.index, "retreat", speed=m.approach_speed_m_s * 2)
        return outcome.status.ok

    # --- re-orientation -----------------------------------------------------------------------
    def _needed_vertical_axis(self, task: BlockTask, body: int) -> np.ndarray | None:
        """The block-frame axis that must point up (or down), or None if it already does."""
        assert task.target is not None and task.spec is not None
        current = self.world.pose(body)[:3, :3].T @ Z
        wanted = task.target[:3, :3].T @ Z
        if task.spec.shape is Shape.CYLINDER:
            options = [wanted]
        else:
            options = [s.T @ wanted for s in box_symmetries(task.spec.extents_m)]
        if any(abs(float(o @ current)) >= COS_AXIS_TOL for o in options):
            return None
        return wanted

    def _staging_spots(self, body: int, new_radius: float) -> list[np.ndarray]:
        """Free table spots with a free corridor towards the base, nearest first.

        Spots outside the build area come first; then spots inside it that keep
        ``STAGING_STRUCTURE_CLEARANCE_M`` from every block placed so far (the spawn ring is
        often too crowded for a long block's turning disc, and the build area is only
        reserved for the plan's blocks: the staged block is picked up again at once); last,
        spots whose corridor towards the base holds a block, which ``turn`` accepts only if
        the arm keeps its distance from every block there.
        """
        m, table, area = self.motion, _table_polygon(SPAWN), build_area()
        others = [self.world.footprint(b) for b in self.world.blocks if b != body]
        placed = [self.world.footprint(p.body) for p in self.placed.values() if p.body != body]
        here = self.world.pose(body)[:2, 3]
        outside, inside, blocked = [], [], []
        for x in np.arange(-0.26, 0.261, 0.02):
            for y in np.arange(-0.76, -0.239, 0.02):
                radius = math.hypot(x, y)
                if not (m.staging_min_reach_m <= radius <= m.staging_max_reach_m):
                    continue
                disc = Point(x, y).buffer(new_radius + SPAWN.footprint_gap_m / 2)
                if not table.contains(disc):
                    continue
                in_area = disc.intersects(area)
                if in_area and any(
                    disc.distance(o) < STAGING_STRUCTURE_CLEARANCE_M for o in placed
                ):
                    continue
                inward = np.array([-x, -y]) / radius
                corridor = LineString(
                    [
                        (x, y),
                        (
                            x + inward[0] * m.staging_corridor_m,
                            y + inward[1] * m.staging_corridor_m,
                        ),
                    ]
                ).buffer(m.staging_corridor_half_width_m)
                if any(disc.intersects(o) for o in others):
                    continue
                if any(corridor.intersects(o) for o in others):
                    blocked.append(np.array([x, y]))
                    continue
                (inside if in_area else outside).append(np.array([x, y]))
        for spots in (outside, inside, blocked):
            spots.sort(key=lambda s: float(np.linalg.norm(s - here)))
        return outside + inside + blocked

    def turn(self, task: BlockTask, body: int, axis: np.ndarray) -> bool:
        """Lay the held block on the face that puts ``axis`` vertical, in a staging spot."""
        m = self.motion
        spec = self.world.blocks[body].spec
        extents = np.asarray(spec.extents_m)
        grip = self.suction.held_offset()
        assert grip is not None
        pose = self.world.pose(body)
        rot = pose[:3, :3]
        horizontal = rot @ axis
        horizontal[2] = 0.0
        horizontal /= np.linalg.norm(horizontal)
        new_height = float(np.abs(axis) @ extents)
        new_radius = float(np.linalg.norm(extents)) / 2.0
        angle_h = math.atan2(horizontal[1], horizontal[0])
        bystanders = [b for b in self.world.blocks if b != body]
        for spot in self._staging_spots(body, new_radius)[:STAGING_CANDIDATES]:
            n = np.array([-spot[0], -spot[1], 0.0]) / math.hypot(*spot)  # towards the base
            angle_n = math.atan2(n[1], n[0])
            beta = min((_wrap(angle_n - angle_h), _wrap(angle_n + math.pi - angle_h)), key=abs)
            upright = yaw_matrix(math.degrees(beta)) @ rot
            tilted = Rotation.from_rotvec(np.cross(Z, n) * (math.pi / 2)).as_matrix() @ upright
            # the cup must stay high enough for the wrist to clear the table
            probe = pose_matrix([spot[0], spot[1], 0.0], tilted) @ np.linalg.inv(grip)
            centre_z = max(
                new_height / 2 + m.release_gap_m, m.horizontal_tool_min_z_m - probe[2, 3]
            )
            release = pose_matrix([spot[0], spot[1], centre_z], tilted)
            air_z = max(centre_z + new_radius + m.clearance_m, pose[2, 3])
            tip_release = release @ np.linalg.inv(grip)
            q_release = solve_tip_high(tip_release, self.robot.joint_positions())
            if (
                q_release is None
                or lowest_joint_z(q_release) < tip_release[2, 3] + m.staging_joint_clearance_m
            ):
                continue
            air_tilted = pose_matrix([spot[0], spot[1], air_z], tilted)
            q_air = solve_tip_path(
                (air_tilted @ np.linalg.inv(grip))[None], q_release, max_jump_rad=np.inf
            )
            if not q_air.all_ok:
                continue
            tip_back = tip_release.copy()
            tip_back[:3, 3] -= tip_release[:3, 2] * STAGING_BACK_OFF_M
            q_back = solve_tip_path(tip_back[None], q_release, max_jump_rad=np.inf)
            if not q_back.all_ok:
                continue
            if any(
                self.robot.clearance(q, bystanders) < STAGING_ARM_CLEARANCE_M
                for q in (q_air.joints[0], q_release, q_back.joints[0])
            ):
                continue
            carry = pose_matrix([spot[0], spot[1], pose[2, 3]], upright)
            if not self._move(
                carry, task.index, "carry to the staging spot", attached=grip
            ).status.ok:
                continue
            air = pose_matrix([spot[0], spot[1], air_z], upright)
            if not self._move(air, task.index, "lower to turning height", attached=grip).status.ok:
                continue
            # the sideways cup needs the wrist-up branch: change branch in the air
            if not self._move_joints(q_air.joints[0], task.index, "tilt the block"):
                return False
            outcome = self._move(
                release,
                task.index,
                "set the block down",
                speed=m.approach_speed_m_s,
                attached=grip,
                stop=lambda: self._support_touch(body),
            )
            self._release()
            tip = self.robot.tip_pose()
            back = tip.copy()
            back[:3, 3] -= tip[:3, 2] * STAGING_BACK_OFF_M  # along the cup's axis, off the face
            self._move(back, task.index, "back off the block", speed=m.approach_speed_m_s * 2)
            up = self.robot.tip_pose()
            up[2, 3] = max(up[2, 3] + m.clearance_m, self._transit_tip_z(None))
            self._move(up, task.index, "rise from the staging spot")
            q_down = solve_tip(pose_matrix(up[:3, 3], down_orientation(0.0)), self.robot.home)
            if q_down is not None:
                self._move_joints(q_down, task.index, "turn the cup down")
            self.world.settle([body], max_seconds=1.0)
            return outcome.status.ok
        self._event("reorientation_failed", task.index, "no reachable free staging spot")
        return False

    # --- whole build ---------------------------------------------------------------------------
    def _grasp_yaw_for(self, task: BlockTask, body: int) -> float:
        """Cup yaw at the pick that splits the block's yaw change evenly before and after."""
        assert task.target is not None and task.spec is not None
        rot = self.world.pose(body)[:3, :3]
        if task.spec.shape is Shape.CYLINDER:
            return 0.0
        changes = []
        for s in box_symmetries(task.spec.extents_m):
            rel = (task.target[:3, :3] @ s) @ rot.T  # world rotation taking now to planned
            if rel[2, 2] > 0.99:
                changes.append(math.atan2(rel[1, 0], rel[0, 0]))
        if not changes:
            return 0.0
        change = min(changes, key=abs)
        return _wrap(-change / 2.0)

    def build_block(self, task: BlockTask) -> bool:
        body = self.bodies[task.index]
        m = self.motion
        for turn in range(m.max_turn_attempts + 1):
            axis = self._needed_vertical_axis(task, body)
            if axis is None:
                break
            if turn == m.max_turn_attempts:
                self._event(
                    "reorientation_failed",
                    task.index,
                    f"still on the wrong face after {turn} turns",
                )
                break
            if not self.pick(task.index, body):
                return False
            if not self.turn(task, body, axis):
                if self.suction.held is not None:
                    self.suction.release()
                return False
        if not self.pick(task.index, body, grasp_yaw=self._grasp_yaw_for(task, body)):
            return False
        return self.place(task, body)

    def _check_knocked(self, current: int) -> None:
        for index, placed in self.placed.items():
            if index == current or placed.knocked:
                continue
            now = self.world.pose(placed.body)
            moved = float(np.linalg.norm(now[:3, 3] - placed.pose[:3, 3])) * 1000.0
            turned = float(rotation_angle(now[:3, :3], placed.pose[:3, :3]))
            if moved > PLACE_TOL_MM or turned > PLACE_TOL_RAD:
                placed.knocked = True
                self._event(
                    "knocked_over",
                    index,
                    f"moved {moved:.1f} mm, turned {turned:.3f} rad "
                    + (
                        "in the final settle" if current < 0 else f"while block {current} was built"
                    ),
                )

    def park(self) -> None:
        if self.suction.held is not None:
            self.suction.release()
        self._rise_to_transit(None, None)
        park = pose_matrix(PARK_TIP, down_orientation(0.0))
        park[2, 3] = max(park[2, 3], self._transit_tip_z(None))
        self._move(park, None, "park")

    def run(self, missing_blocks: list[str]) -> ExecutionResult:
        start = time.perf_counter()
        placed_ok: dict[int, bool] = {}
        for task in self.tasks:
            if task.spec is None:
                continue
            ok = self.build_block(task)
            if self.suction.held is not None:
                self.suction.release()
            placed_ok[task.index] = ok
            self.world.settle(max_seconds=self.motion.settle_after_place_s)
            body = self.bodies[task.index]
            self.placed[task.index] = _Placed(body, self.world.pose(body))
            self._check_knocked(task.index)
            self.recorder.keyframe(f"block{task.index:02d}")
        self.park()
        self.world.settle()
        self._check_knocked(-1)
        self.recorder.final()
        gif = self.recorder.write_gif()
        outcomes = [self._outcome(t, placed_ok.get(t.index, False)) for t in self.tasks]
        correct = sum(o.ok for o in outcomes)
        return ExecutionResult(
            success=bool(outcomes) and correct == len(outcomes) and not missing_blocks,
            blocks_correct=correct,
            blocks_total=len(outcomes),
            missing_blocks=list(missing_blocks),
            blocks=outcomes,
            events=self.events,
            sim_seconds=round(self.world.sim_seconds, 4),
            wall_seconds=round(time.perf_counter() - start, 4),
            keyframes=[str(p) for p in self.recorder.keyframes],
            gif=None if gif is None else str(gif),
            views={k: str(v) for k, v in self.recorder.views.items()},
            render_seconds=round(self.recorder.render_seconds, 4),
            seed=self.seed,
            spawn_sampled=self.spawn_sampled,
        )

    def _outcome(self, task: BlockTask, placed: bool) -> BlockOutcome:
        planned = [round(v, 3) for v in task.planned_mm]
        if task.spec is None or task.target is None:
            return BlockOutcome(
                index=task.index,
                name=task.name,
                instance=None,
                planned_mm=planned,
                final_mm=None,
                error_mm=None,
                orientation_error_rad=None,
                ok=False,
                missing=True,
            )
        pose = self.world.pose(self.bodies[task.index])
        centre = np.asarray((*TABLE_CENTER_M, 0.0))
        final_mm = (pose[:3, 3] - centre) * 1000.0
        error_mm = float(np.linalg.norm(pose[:3, 3] - task.target[:3, 3])) * 1000.0
        angle = orientation_error(task.spec, pose[:3, :3], task.target[:3, :3])
        record = self.placed.get(task.index)
        moved = bool(record and record.knocked)
        return BlockOutcome(
            index=task.index,
            name=task.name,
            instance=task.instance,
            planned_mm=planned,
            final_mm=[round(float(v), 3) for v in final_mm],
            error_mm=round(error_mm, 3),
            orientation_error_rad=round(angle, 4),
            ok=error_mm <= PLACE_TOL_MM and angle <= PLACE_TOL_RAD,
            placed=placed,
            moved=moved,
            fell=placed and angle > PLACE_TOL_RAD,
        )


def _unbuilt(
    tasks: list[BlockTask], missing_blocks: list[str], seed: int, reason: str, wall: float
) -> ExecutionResult:
    """The result of a build that could not start: every block unplaced, one event."""
    outcomes = [
        BlockOutcome(
            index=t.index,
            name=t.name,
            instance=t.instance,
            planned_mm=[round(v, 3) for v in t.planned_mm],
            final_mm=None,
            error_mm=None,
            orientation_error_rad=None,
            ok=False,
            missing=t.spec is None,
        )
        for t in tasks
    ]
    return ExecutionResult(
        success=False,
        blocks_correct=0,
        blocks_total=len(tasks),
        missing_blocks=list(missing_blocks),
        blocks=outcomes,
        events=[Event(type="spawn_failed", detail=reason)],
        sim_seconds=0.0,
        wall_seconds=round(wall, 4),
        keyframes=[],
        gif=None,
        seed=seed,
        spawn_sampled=False,
    )


def execute_tasks(
    tasks: list[BlockTask],
    missing_blocks: list[str],
    *,
    seed: int = 0,
    out_dir: Path | None = None,
    gif: bool = False,
    record: bool = True,
    motion: MotionParams = MOTION,
) -> ExecutionResult:
    """Build prepared tasks in a fresh world (see ``execute_plan``)."""
    start = time.perf_counter()
    try:
        build = Build(tasks, seed, out_dir if record else None, gif and record, motion)
    except SimulationError as exc:  # e.g. more blocks than the table can hold: nothing built
        return _unbuilt(tasks, missing_blocks, seed, str(exc), time.perf_counter() - start)
    try:
        result = build.run(missing_blocks)
    finally:
        build.close()
    result.wall_seconds = round(time.perf_counter() - start, 4)
    return result


def execute_plan(
    plan: AssemblyPlan,
    blockset: BlockSet,
    *,
    seed: int = 0,
    out_dir: Path | None = None,
    gif: bool = False,
    record: bool = True,
    motion: MotionParams = MOTION,
) -> ExecutionResult:
    """Build ``plan`` with the simulated UR5e from blocks of ``blockset``.

    Args:
        seed: seeds the spawn layout (the only random choice).
        out_dir: where keyframes, final views and the GIF go (nothing is written if None).
        gif: also record the whole build as a GIF at the paper's 8 frames per sim second.
        record: render keyframes and final views (off for trials: nothing is rendered).
    """
    tasks, missing = tasks_from_plan(plan, blockset)
    return execute_tasks(
        tasks, missing, seed=seed, out_dir=out_dir, gif=gif, record=record, motion=motion
    )
