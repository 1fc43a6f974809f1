"""The build loop: the UR5e builds an allocated plan, block by block, in plan order.

Per block (DESIGN §1): pick it from the spawn ring; if it must lie on another face, turn it
in a free staging spot (``reorient``) and pick it again, once more if the first turn did
not land it right; place it at the planned pose (``primitives``); settle; keyframe.
Afterwards the arm parks, the world settles, and every block is compared with the plan
(box symmetry and cylinder yaw do not count as errors, ``symmetry``).
"""

from __future__ import annotations

import time
from collections.abc import Sequence
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from idfra.blocks import BlockSet
from idfra.config import MOTION, PLACE_TOL_MM, PLACE_TOL_RAD, TABLE_CENTER_M, MotionParams
from idfra.errors import SimulationError
from idfra.outcome import BlockOutcome, Event, ExecutionResult
from idfra.plan import AssemblyPlan
from idfra.sim.kinematics import rotation_angle
from idfra.sim.primitives import Arm
from idfra.sim.recording import Recorder
from idfra.sim.reorient import turn
from idfra.sim.robot import UR5e
from idfra.sim.suction import Suction
from idfra.sim.symmetry import needed_vertical_axis, orientation_error, split_grasp_yaw
from idfra.sim.tasks import BlockTask, tasks_from_plan
from idfra.sim.world import World

__all__ = [
    "BlockOutcome",
    "BlockTask",
    "Build",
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


@dataclass
class Build:
    """One build in its own world: the arm, the recorder, the log."""

    tasks: list[BlockTask]
    seed: int
    out_dir: Path | None = None
    gif: bool = False
    motion: MotionParams = MOTION
    events: list[Event] = field(default_factory=list)

    def __post_init__(self) -> None:
        self.world = World()
        robot = UR5e(self.world, self.motion)
        self.arm = Arm(self.world, robot, Suction(self.world, robot), self.motion, self.events)
        self.recorder = Recorder(self.world, self.out_dir, gif=self.gif, robot=robot.body)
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

    def build_block(self, task: BlockTask) -> bool:
        """Turn the block onto its planned face if it must, then pick and place it."""
        assert task.target is not None and task.spec is not None
        body = self.bodies[task.index]
        arm, m = self.arm, self.motion
        for attempt in range(m.max_turn_attempts + 1):
            now = self.world.pose(body)[:3, :3]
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
        yaw = split_grasp_yaw(task.spec, self.world.pose(body)[:3, :3], task.target[:3, :3])
        if not arm.pick(task.index, body, grasp_yaw=yaw):
            return False
        return arm.place(task, body)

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
            ok = self.build_block(task)
            self.arm.drop_held()
            placed_ok[task.index] = ok
            self.world.settle(max_seconds=self.motion.settle_after_place_s)
            body = self.bodies[task.index]
            self.placed[task.index] = _Placed(body, self.world.pose(body))
            self._check_knocked(task.index)
            self.recorder.keyframe(f"block{task.index:02d}", block_index=task.index)
        self.arm.park()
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
            keyframes=list(self.recorder.keyframes),
            gif=None if gif is None else str(gif),
            views={k: str(v) for k, v in self.recorder.views.items()},
            render_seconds=round(self.recorder.render_seconds, 4),
            seed=self.seed,
            spawn_sampled=self.spawn_sampled,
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
