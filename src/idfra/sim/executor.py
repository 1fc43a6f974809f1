"""The build loop: the UR5e builds an allocated plan, block by block, in plan order.

Per block (DESIGN §1): pick it from the spawn ring; if it must lie on another face, turn it
in a free staging spot (``reorient``) and pick it again, once more if the first turn did
not land it right; place it at the planned pose (``primitives``); settle; keyframe.
Afterwards the arm parks, the world settles, and every block is compared with the plan
(box symmetry and cylinder yaw do not count as errors, ``symmetry``).
"""

from __future__ import annotations

import time
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from idfra.blocks import BlockSet
from idfra.config import (
    MOTION,
    PICK_ATTEMPTS_CLOSED_LOOP,
    PLACE_CORRECT_MAX_TRIES,
    PLACE_CORRECT_TOL_MM,
    PLACE_CORRECT_TOL_RAD,
    PLACE_TOL_MM,
    PLACE_TOL_RAD,
    SUCTION,
    TABLE_CENTER_M,
    MotionParams,
    SuctionParams,
)
from idfra.errors import InputError, SimulationError
from idfra.inventory import yaw_matrix
from idfra.outcome import BlockOutcome, Event, ExecutionResult
from idfra.plan import AssemblyPlan
from idfra.sim.belief import PoseBelief
from idfra.sim.clearpath import PathCheck
from idfra.sim.kinematics import rotation_angle
from idfra.sim.layout import SpawnPose, layout_for, unused_blocks
from idfra.sim.primitives import Arm
from idfra.sim.protective import ProtectiveStop
from idfra.sim.recording import Recorder
from idfra.sim.reorient import turn
from idfra.sim.robot import UR5e
from idfra.sim.suction import Suction
from idfra.sim.symmetry import needed_vertical_axis, orientation_error, split_grasp_yaw
from idfra.sim.tasks import BlockTask, tasks_from_plan
from idfra.sim.world import BlockSpec, World

__all__ = [
    "BlockOutcome",
    "BlockTask",
    "Build",
    "BuildOptions",
    "Event",
    "ExecutionResult",
    "execute_plan",
    "execute_tasks",
]


@dataclass
class _Placed:
    body: int
    pose: np.ndarray  # settled pose right after its placement
    knocked: bool = False


@dataclass(frozen=True)
class BuildOptions:
    """How a build differs from the paper's default one.

    Args:
        pose_noise_mm: standard deviation of the Gaussian noise on each block position the
            robot reads (x and y), as a camera would give it; 0 reads the true pose.
        pose_noise_deg: the same for the block's yaw.
        spawn_all: spawn the blocks of the set the plan does not use as well.
        layout: the spawn pose of every used block (from a layout file), instead of a
            sampled layout; the unused blocks are then not spawned.
        unused: the unused blocks to spawn with ``spawn_all`` (filled by ``execute_plan``).
        suction: the cup's rating.
        open_loop: never look at a placed block again (the paper's robot); otherwise each
            placed block is read and, seen off its target, re-gripped and placed again, and
            a pick whose cup did not seal is tried up to ``PICK_ATTEMPTS_CLOSED_LOOP`` times
            under perception noise.
    """

    pose_noise_mm: float = 0.0
    pose_noise_deg: float = 0.0
    spawn_all: bool = False
    layout: dict[str, SpawnPose] | None = None  # instance name -> pose
    unused: tuple[BlockSpec, ...] = ()
    suction: SuctionParams = SUCTION
    open_loop: bool = False

    def __post_init__(self) -> None:
        for name in ("pose_noise_mm", "pose_noise_deg"):
            value = getattr(self, name)
            if not np.isfinite(value) or value < 0:
                raise InputError(f"{name.replace('_', '-')}: expected >= 0, got {value}")

    @property
    def noisy(self) -> bool:
        return self.pose_noise_mm > 0 or self.pose_noise_deg > 0


NOISE_STREAM = 7919  # seeds the perception noise apart from the spawn layout


@dataclass
class Build:
    """One build in its own world: the arm, the recorder, the log."""

    tasks: list[BlockTask]
    seed: int
    out_dir: Path | None = None
    gif: bool = False
    motion: MotionParams = MOTION
    events: list[Event] = field(default_factory=list)
    options: BuildOptions = BuildOptions()

    def __post_init__(self) -> None:
        self.world = World()
        robot = UR5e(self.world, self.motion)
        perceive = self._noisy_reader() if self.options.noisy else None
        suction = Suction(self.world, robot, self.options.suction)
        self.guard = ProtectiveStop(self.world, robot.body, lambda: suction.held)
        robot.guard = self.guard
        # the closed-loop robot reads a noisy block again after each pick that did not seal
        arm_motion = (
            self.motion
            if self.options.open_loop or not self.options.noisy
            else replace(
                self.motion,
                max_pick_attempts=max(self.motion.max_pick_attempts, PICK_ATTEMPTS_CLOSED_LOOP),
            )
        )
        self.arm = Arm(self.world, robot, suction, arm_motion, self.events, perceive)
        if perceive is not None and not self.options.open_loop:
            self.arm.belief = PoseBelief(
                perceive,
                self.options.pose_noise_mm / 1000.0,
                float(np.radians(self.options.pose_noise_deg)),
            )
        self.arm.paths = PathCheck(self.world, robot)
        self.recorder = Recorder(self.world, self.out_dir, gif=self.gif, robot=robot.body)
        rng = np.random.default_rng(self.seed)
        present = [t for t in self.tasks if t.spec is not None]
        specs = [t.spec for t in present if t.spec is not None]
        try:
            if self.options.layout is not None:
                poses = layout_for(present, self.options.layout)
                bodies = [
                    self.world.add_block(
                        spec,
                        (pose.x_m, pose.y_m, spec.extents_m[2] / 2),
                        yaw_matrix(np.degrees(pose.yaw_rad)),
                    )
                    for spec, pose in zip(specs, poses, strict=True)
                ]
                self.spawn_sampled = True
            else:
                extra = list(self.options.unused) if self.options.spawn_all else []
                spawned, self.spawn_sampled = self.world.spawn_upright(specs + extra, rng)
                bodies = spawned[: len(specs)]
        except (SimulationError, InputError):
            self.world.close()  # the caller never gets a Build to close
            raise
        self.bodies = {t.index: b for t, b in zip(present, bodies, strict=True)}
        self.placed: dict[int, _Placed] = {}
        self.world.settle(max_seconds=0.5)

    def close(self) -> None:
        self.world.close()

    def _noisy_reader(self) -> Callable[[int], np.ndarray]:
        """Block poses as a camera reads them: Gaussian noise on x, y and yaw."""
        rng = np.random.default_rng([self.seed, NOISE_STREAM])
        sigma_m = self.options.pose_noise_mm / 1000.0
        sigma_rad = np.radians(self.options.pose_noise_deg)

        def read(body: int) -> np.ndarray:
            pose = self.world.pose(body).copy()
            pose[:2, 3] += rng.normal(0.0, sigma_m, 2) if sigma_m > 0 else 0.0
            if sigma_rad > 0:
                turn = yaw_matrix(np.degrees(rng.normal(0.0, sigma_rad)))
                pose[:3, :3] = turn @ pose[:3, :3]
            return pose

        return read

    def build_block(self, task: BlockTask) -> bool:
        """Turn the block onto its planned face if it must, then pick and place it."""
        assert task.target is not None and task.spec is not None
        body = self.bodies[task.index]
        arm, m = self.arm, self.motion
        for attempt in range(m.max_turn_attempts + 1):
            now = arm.perceived_pose(body)[:3, :3]
            axis = needed_vertical_axis(task.spec, now, task.target[:3, :3])
            if axis is None:
                break
            if attempt == m.max_turn_attempts:
                arm.event(
                    "reorientation_failed",
                    task.index,
                    f"still on the wrong face after {attempt} turns",
                )
                break
            if not arm.pick(task.index, body):
                return False
            if not turn(arm, task, body, axis, [p.body for p in self.placed.values()]):
                arm.drop_held()
                return False
        seen = arm.perceived_pose(body)[:3, :3]
        yaw = split_grasp_yaw(task.spec, seen, task.target[:3, :3])
        if not arm.pick(task.index, body, grasp_yaw=yaw):
            return False
        return arm.place(task, body)

    def _correct(self, task: BlockTask, ok: bool, dropped: bool) -> bool:
        """Read the placed block's pose; while it is seen off its target, re-grip it and place
        it again; a block the cup let go of on its way is read where it fell and built again
        (``PLACE_CORRECT_MAX_TRIES`` at most, each a ``correction`` event). Whether the last
        placement ended well (a placement that fails otherwise ends the corrections).

        Args:
            ok: whether the first placement ended well.
            dropped: whether the cup let go of the block during it.
        """
        assert task.target is not None and task.spec is not None
        body = self.bodies[task.index]
        for attempt in range(1, PLACE_CORRECT_MAX_TRIES + 1):
            budget = f"(correction {attempt} of {PLACE_CORRECT_MAX_TRIES})"
            if ok:
                seen = self.arm.perceived_pose(body)
                off_mm = float(np.linalg.norm(seen[:3, 3] - task.target[:3, 3])) * 1000.0
                turned = orientation_error(task.spec, seen[:3, :3], task.target[:3, :3])
                if off_mm <= PLACE_CORRECT_TOL_MM and turned <= PLACE_CORRECT_TOL_RAD:
                    break
                why = f"seen {off_mm:.1f} mm and {turned:.3f} rad off its target: re-gripped"
                self.arm.event("correction", task.index, f"{why} and placed again {budget}")
            elif dropped:
                why = "dropped on its way: read where it fell and built again"
                self.arm.event("correction", task.index, f"{why} {budget}")
            else:
                break
            ok, dropped = self._attempt(task)
            if self.guard.tripped is not None:
                return False
        return ok

    def _attempt(self, task: BlockTask) -> tuple[bool, bool]:
        """Build the block once and let it settle: whether that ended well, and whether the
        cup let go of the block on the way."""
        mark = len(self.events)
        ok = self.build_block(task)
        dropped = any(e.type == "dropped" for e in self.events[mark:])
        if self.guard.tripped is None:
            self.arm.drop_held()
            self.world.settle(max_seconds=self.motion.settle_after_place_s)
        return ok, dropped

    def _check_knocked(self, current: int) -> None:
        for index, placed in self.placed.items():
            if index == current or placed.knocked:
                continue
            now = self.world.pose(placed.body)
            moved = float(np.linalg.norm(now[:3, 3] - placed.pose[:3, 3])) * 1000.0
            turned = float(rotation_angle(now[:3, :3], placed.pose[:3, :3]))
            if moved > PLACE_TOL_MM or turned > PLACE_TOL_RAD:
                placed.knocked = True
                self.arm.event(
                    "knocked_over",
                    index,
                    f"moved {moved:.1f} mm, turned {turned:.3f} rad "
                    + (
                        "in the final settle" if current < 0 else f"while block {current} was built"
                    ),
                )

    def run(self, missing_blocks: list[str]) -> ExecutionResult:
        start = time.perf_counter()
        placed_ok: dict[int, bool] = {}
        for task in self.tasks:
            if task.spec is None:
                continue
            ok, dropped = self._attempt(task)
            if not self.options.open_loop and self.guard.tripped is None:
                ok = self._correct(task, ok, dropped)
            if self.guard.tripped is not None:
                # a protective stop ends the build: the arm holds still, the cup keeps its
                # vacuum, and every block stays where it is
                placed_ok[task.index] = False
                self._check_knocked(task.index)
                self.recorder.keyframe(f"block{task.index:02d}", block_index=task.index)
                break
            placed_ok[task.index] = ok
            body = self.bodies[task.index]
            self.placed[task.index] = _Placed(body, self.world.pose(body))
            self._check_knocked(task.index)
            self.recorder.keyframe(f"block{task.index:02d}", block_index=task.index)
        if self.guard.tripped is None:
            self.arm.park()
            self.world.settle()
            self._check_knocked(-1)
        self.recorder.final()
        gif = self.recorder.write_gif()
        outcomes = [self._outcome(t, placed_ok.get(t.index, False)) for t in self.tasks]
        correct = sum(o.ok for o in outcomes)
        robot = self.arm.robot
        return ExecutionResult(
            success=bool(outcomes)
            and correct == len(outcomes)
            and not missing_blocks
            and self.guard.tripped is None,
            blocks_correct=correct,
            blocks_total=len(outcomes),
            missing_blocks=list(missing_blocks),
            blocks=outcomes,
            events=self.events,
            sim_seconds=round(self.world.sim_seconds, 4),
            wall_seconds=round(time.perf_counter() - start, 4),
            keyframes=list(self.recorder.keyframes),
            gif=None if gif is None else str(gif),
            views={k: str(v) for k, v in self.recorder.views.items()},
            render_seconds=round(self.recorder.render_seconds, 4),
            seed=self.seed,
            spawn_sampled=self.spawn_sampled,
            peak_joint_speed_rad_s=[round(float(v), 4) for v in robot.peak_joint_speed],
            peak_tcp_speed_m_s=round(robot.peak_tcp_speed, 4),
            robot_seconds=round(robot.robot_seconds, 3),
        )

    def _outcome(self, task: BlockTask, placed: bool) -> BlockOutcome:
        planned = _mm(task.planned_mm)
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
            final_mm=_mm(final_mm),
            error_mm=round(error_mm, 3),
            orientation_error_rad=round(angle, 4),
            ok=error_mm <= PLACE_TOL_MM and angle <= PLACE_TOL_RAD,
            placed=placed,
            moved=moved,
            fell=placed and angle > PLACE_TOL_RAD,
        )


def _mm(values: Sequence[float] | np.ndarray) -> tuple[float, float, float]:
    """A position in mm, rounded to the micrometre for the record."""
    x, y, z = (round(float(v), 3) for v in values)
    return (x, y, z)


def _unbuilt(
    tasks: list[BlockTask], missing_blocks: list[str], seed: int, reason: str, wall: float
) -> ExecutionResult:
    """The result of a build that could not start: every block unplaced, one event."""
    outcomes = [
        BlockOutcome(
            index=t.index,
            name=t.name,
            instance=t.instance,
            planned_mm=_mm(t.planned_mm),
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
    options: BuildOptions = BuildOptions(),
) -> ExecutionResult:
    """Build prepared tasks in a fresh world (see ``execute_plan``)."""
    start = time.perf_counter()
    try:
        build = Build(
            tasks, seed, out_dir if record else None, gif and record, motion, options=options
        )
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
    options: BuildOptions = BuildOptions(),
) -> ExecutionResult:
    """Build ``plan`` with the simulated UR5e from blocks of ``blockset``.

    Args:
        seed: seeds the spawn layout (and the perception noise, if any).
        out_dir: where keyframes, final views and the GIF go (nothing is written if None).
        gif: also record the whole build as a GIF at the paper's 8 frames per sim second.
        record: render keyframes and final views (off for trials: nothing is rendered).
        options: perception noise, the unused blocks, a measured layout.
    """
    tasks, missing = tasks_from_plan(plan, blockset)
    options = prepare_options(tasks, blockset, options)
    return execute_tasks(
        tasks,
        missing,
        seed=seed,
        out_dir=out_dir,
        gif=gif,
        record=record,
        motion=motion,
        options=options,
    )


def prepare_options(
    tasks: list[BlockTask], blockset: BlockSet, options: BuildOptions
) -> BuildOptions:
    """Fill in the unused blocks of the set when ``spawn_all`` asks for them."""
    if options.spawn_all and options.layout is None and not options.unused:
        return replace(options, unused=tuple(unused_blocks(tasks, blockset)))
    return options
