"""Static stability: spawn every block at its planned pose, let gravity act, measure drift.

An empty PyBullet world per check (DESIGN §7: no global simulator state) with the paper's
parameters (DESIGN §4) and the calibrated contact model (``sim.contact``). A closed world is
emptied of its blocks and kept, with its ground and collision shapes, for the thread's next
world (``kept_worlds``: connecting, or resetting, costs more than a short check); a world owns
its client alone while it is open. A plan is ``stable`` iff after
settling every block stayed within ``CHECK_TOL_MM`` and ``CHECK_TOL_RAD`` of where it
started (``CHECK_TOLERANCE``; Blox-Net's check keeps its looser ``PLACE_TOLERANCE``);
``stable_in_order`` iff every prefix of the build order is stable on its own (what the
robot meets while building).
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, replace

from idfra import kept_worlds
from idfra.bullet import pybullet
from idfra.config import (
    CHECK_TOL_MM,
    CHECK_TOL_RAD,
    FALL_FINISH,
    PHYSICS,
    PLACE_TOL_MM,
    PLACE_TOL_RAD,
    RENDER_TABLE_RGBA,
    TABLE_HALF_EXTENT_M,
    FallFinish,
    PhysicsParams,
)
from idfra.plan import AssemblyPlan, PlacedBlock
from idfra.sim.bodies import block_collision_shape, create_block_body
from idfra.sim.contact import configure_solver, configure_surface
from idfra.sim.settle import Pose, settle, turn_angle

GROUND_HALF_EXTENT_M = 5.0
# Beyond this many blocks the prefix-by-prefix check is skipped (reported as unknown).
MAX_PREFIX_CHECK_BLOCKS = 60


@dataclass(frozen=True)
class PoseTolerance:
    """How far a block may end from its planned pose and still count as resting there."""

    mm: float
    rad: float


CHECK_TOLERANCE = PoseTolerance(CHECK_TOL_MM, CHECK_TOL_RAD)  # idfra's stability check
PLACE_TOLERANCE = PoseTolerance(PLACE_TOL_MM, PLACE_TOL_RAD)  # Blox-Net's check, the robot


@dataclass(frozen=True)
class BlockDrift:
    displacement_mm: float
    rotation_change_rad: float

    def within(self, tolerance: PoseTolerance) -> bool:
        return self.displacement_mm <= tolerance.mm and self.rotation_change_rad <= tolerance.rad


@dataclass(frozen=True)
class StabilityResult:
    stable: bool
    drifts: list[BlockDrift]
    sim_seconds: float

    @property
    def max_displacement_mm(self) -> float:
        return max((d.displacement_mm for d in self.drifts), default=0.0)


def _drift(
    now: tuple[Sequence[float], Sequence[float]], planned: tuple[Sequence[float], Sequence[float]]
) -> BlockDrift:
    """How far a body at pose ``now`` is from its ``planned`` one."""
    (now_pos, now_orn), (position, orientation) = now, planned
    return BlockDrift(1000.0 * math.dist(now_pos, position), turn_angle(now_orn, orientation))


def planned_pose(block: PlacedBlock) -> tuple[tuple[float, float, float], tuple[float, ...]]:
    """World pose (m, xyzw) of a block of the check world (plan frame = world frame here)."""
    assert block.position.z is not None, "resolve heights before simulating"
    position = (block.position.x / 1000.0, block.position.y / 1000.0, block.position.z / 1000.0)
    return position, tuple(pybullet.getQuaternionFromEuler((0.0, 0.0, math.radians(block.yaw))))


def finishing(params: PhysicsParams, finish: FallFinish = FALL_FINISH) -> PhysicsParams:
    """``params`` with the solver that finishes a decided fall (``FallFinish``)."""
    return replace(params, dt=finish.dt, solver_iterations=finish.solver_iterations)


class StabilityWorld:
    """A PyBullet world with a ground plane (the table top at z = 0) and plan blocks."""

    def __init__(
        self,
        params: PhysicsParams = PHYSICS,
        *,
        visual: bool = False,
        tolerance: PoseTolerance = CHECK_TOLERANCE,
    ) -> None:
        """Args:
        visual: give bodies visual shapes in their planned colours (for renders).
        tolerance: how far a block may end from its planned pose and still stand.
        """
        self.params = params
        self.visual = visual
        self.tolerance = tolerance
        self._kept = kept_worlds.take(params, keep=not visual)
        self.client = self._kept.client
        self._open = True
        configure_solver(self.client, params)
        if self._kept.params is None:
            self.ground = self._make_ground()
            if not visual:  # kept for the next world of these parameters
                self._kept.params, self._kept.ground = params, self.ground
        else:
            self.ground = self._kept.ground
        self.bodies: list[int] = []
        self.poses: list[tuple[tuple[float, float, float], tuple[float, ...]]] = []

    def _make_ground(self) -> int:
        params = self.params
        half = [GROUND_HALF_EXTENT_M, GROUND_HALF_EXTENT_M, 0.05]
        ground_shape = self.client.createCollisionShape(pybullet.GEOM_BOX, halfExtents=half)
        ground_visual = -1
        if self.visual:
            table = [TABLE_HALF_EXTENT_M, TABLE_HALF_EXTENT_M, 0.05]
            ground_visual = self.client.createVisualShape(
                pybullet.GEOM_BOX, halfExtents=table, rgbaColor=RENDER_TABLE_RGBA
            )
        ground: int = self.client.createMultiBody(
            0.0, ground_shape, ground_visual, [0.0, 0.0, -0.05]
        )
        self.client.changeDynamics(ground, -1, lateralFriction=params.lateral_friction)
        configure_surface(self.client, ground, params)
        return ground

    def add(self, block: PlacedBlock) -> int:
        ex, ey, ez = (e / 1000.0 for e in block.extents_mm)
        extents = (ex, ey, ez)
        position, orientation = planned_pose(block)
        shape = None if self.visual else self._kept.collision_shape(block.shape, extents)
        configured = shape is not None
        if shape is None and not self.visual:  # kept for the blocks of this size to come
            shape = block_collision_shape(self.client, block.shape, extents)
            self._kept.keep_shape(block.shape, extents, shape)
        body = create_block_body(
            self.client,
            block.shape,
            extents,
            position,
            orientation,
            self.params,
            rgba=block.color if self.visual else None,
            collision_shape=shape,
            shape_configured=configured,
        )
        self.bodies.append(body)
        self.poses.append((position, orientation))
        return int(body)

    def reset_to_plan(self) -> None:
        for body, (position, orientation) in zip(self.bodies, self.poses, strict=True):
            self.client.resetBasePositionAndOrientation(body, position, orientation)
            self.client.resetBaseVelocity(body, [0.0, 0.0, 0.0], [0.0, 0.0, 0.0])

    def drifts(self) -> list[BlockDrift]:
        return [
            _drift(self.client.getBasePositionAndOrientation(body), planned)
            for body, planned in zip(self.bodies, self.poses, strict=True)
        ]

    def settle(
        self,
        *,
        stop_when_unstable: bool,
        max_seconds: float | None = None,
        end_fall_at_rest: bool = False,
        finish: FallFinish | None = None,
    ) -> StabilityResult:
        """Step until everything rests (the drift rule of ``sim.settle``), a block leaves
        tolerance (when asked to stop then), or the settle time (``max_seconds``, else
        ``params.settle_seconds``) runs out.

        Args:
            end_fall_at_rest: once a block has left tolerance, stop as soon as the fall has
                come to rest (``sim.settle``'s ``fallen``), not after the long window.
            finish: once a block has left tolerance (the verdict is known), step on with
                this solver (``FallFinish``) for the rest of the settle time, until the
                fall rests by its drift bounds (with ``end_fall_at_rest``) or the long
                window; the world's own solver is set back before returning.
        """

        def left_tolerance() -> bool:
            return not all(d.within(self.tolerance) for d in self.drifts())

        def fallen(poses: list[Pose]) -> bool:
            return not all(
                _drift(now, planned).within(self.tolerance)
                for now, planned in zip(poses, self.poses, strict=True)
            )

        end_fall = fallen if end_fall_at_rest else None
        if stop_when_unstable or finish is None:
            outcome = settle(
                self.client,
                self.bodies,
                self.params,
                self._step,
                max_seconds=max_seconds,
                stop=left_tolerance if stop_when_unstable else None,
                fallen=end_fall,
            )
            seconds = outcome.seconds
        else:
            seconds = self._settle_then_finish(max_seconds, left_tolerance, end_fall, finish)
        drifts = self.drifts()
        return StabilityResult(all(d.within(self.tolerance) for d in drifts), drifts, seconds)

    def _settle_then_finish(
        self,
        max_seconds: float | None,
        left_tolerance: Callable[[], bool],
        fallen: Callable[[list[Pose]], bool] | None,
        finish: FallFinish,
    ) -> float:
        """Settle with the world's solver until a block leaves tolerance, then with
        ``finish``'s for what is left of the settle time; the simulated seconds."""
        budget = self.params.settle_seconds if max_seconds is None else max_seconds
        verdict = settle(
            self.client,
            self.bodies,
            self.params,
            self._step,
            max_seconds=budget,
            stop=left_tolerance,
        )
        left = budget - verdict.seconds
        if not verdict.stopped or left < 0.5 * finish.dt:
            return verdict.seconds
        solver = finishing(self.params, finish)
        configure_solver(self.client, solver)
        try:
            rest = settle(
                self.client,
                self.bodies,
                solver,
                self._step,
                max_seconds=left,
                fallen=fallen,
                fall_rest_mm=finish.rest_drift_mm,
                fall_rest_rad=finish.rest_drift_rad,
            )
        finally:
            configure_solver(self.client, self.params)
        return verdict.seconds + rest.seconds

    def _step(self, n: int) -> None:
        for _ in range(n):
            self.client.stepSimulation()

    def close(self) -> None:
        if self._open:
            self._open = False
            kept_worlds.give_back(self._kept)

    def __enter__(self) -> StabilityWorld:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()


def check_stability(
    plan: AssemblyPlan,
    params: PhysicsParams = PHYSICS,
    *,
    max_seconds: float | None = None,
    settle_falls: bool = True,
    finish: FallFinish | None = FALL_FINISH,
) -> StabilityResult:
    """The whole plan at once: does every block stay where it was planned?

    Args:
        max_seconds: settle at most this long (``params.settle_seconds`` when None).
        settle_falls: let a plan that falls come to rest, so the drifts say where its blocks
            ended; False stops as soon as a block leaves tolerance (the verdict is known;
            the drifts are then those of that moment).
        finish: with ``settle_falls``, the solver that finishes a fall once a block has
            left tolerance (``FallFinish``); None keeps ``params``' to the end.
    """
    with StabilityWorld(params) as world:
        for block in plan.blocks:
            world.add(block)
        return world.settle(
            stop_when_unstable=not settle_falls,
            max_seconds=max_seconds,
            end_fall_at_rest=settle_falls,
            finish=finish,
        )


def check_stable_in_order(
    plan: AssemblyPlan,
    params: PhysicsParams = PHYSICS,
    *,
    skip_full: bool = True,
    proven: Sequence[bool] | None = None,
    falls: Sequence[bool] | None = None,
) -> bool | None:
    """Is every prefix of the build order stable on its own? None for very large plans.

    Args:
        skip_full: the full plan is the last prefix; skip it when the caller checked it.
        proven: per prefix (entry k: blocks 0..k), True where another check (statics)
            already showed it stands; those prefixes are not simulated.
        falls: per prefix, True where another check (statics) showed it tips clearly, so
            that the simulation would tip it too: any such prefix answers False unsimulated.
    """
    n = len(plan.blocks)
    if n > MAX_PREFIX_CHECK_BLOCKS:
        return None
    last = n - 1 if skip_full else n
    if falls is not None and any(falls[:last]):
        return False
    if proven is not None and all(proven[:last]):
        return True  # nothing left to simulate
    with StabilityWorld(params) as world:
        for k, block in enumerate(plan.blocks[:last]):
            world.add(block)
            if proven is not None and proven[k]:
                continue
            world.reset_to_plan()
            if not world.settle(stop_when_unstable=True).stable:
                return False
    return True
