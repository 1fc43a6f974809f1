"""The stability world's parts one at a time: planned poses, drifts, the visual table and
blocks, the reset to the plan, the settle's time budgets and the prefix check's counting."""

import math
from dataclasses import replace

import pytest

import idfra.physics as physics
from idfra import kept_worlds
from idfra.config import FALL_FINISH, PHYSICS, RENDER_TABLE_RGBA, TABLE_HALF_EXTENT_M
from idfra.physics import (
    MAX_PREFIX_CHECK_BLOCKS,
    StabilityWorld,
    check_stability,
    check_stable_in_order,
    planned_pose,
)
from idfra.plan import AssemblyPlan
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)
POST = (25, 25, 50)
ON_TABLE = plan(cuboid(0, 0, 12.5, CUBE))
STACKED = plan(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 37.5, CUBE))
TIPPING = (cuboid(0, 0, 25, POST), cuboid(17, 0, 62.5, CUBE))  # the cube tips off the post
TIPS = plan(*TIPPING)
CHECK_STEPS = round(PHYSICS.rest_check_seconds / PHYSICS.dt)  # one rest check
CHECK_S = CHECK_STEPS * PHYSICS.dt


def _world(blocks: AssemblyPlan, params=PHYSICS, **options) -> StabilityWorld:
    world = StabilityWorld(params, **options)
    for block in blocks.blocks:
        world.add(block)
    return world


def test_a_planned_pose_is_metres_and_a_turn_about_z():
    block = plan(cuboid(30, -40, 12.5, CUBE, yaw=90)).blocks[0]
    position, orientation = planned_pose(block)
    assert position == (0.03, -0.04, 0.0125)
    assert orientation == pytest.approx((0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4)))
    unresolved = plan(cuboid(0, 0, None, CUBE)).blocks[0]
    with pytest.raises(AssertionError, match=r"^resolve heights before simulating$"):
        planned_pose(unresolved)


def test_a_drift_is_millimetres_from_the_planned_pose():
    with _world(plan(cuboid(10, 20, 12.5, CUBE))) as world:
        (body,) = world.bodies
        world.client.resetBasePositionAndOrientation(body, (0.013, 0.024, 0.0125), (0, 0, 0, 1))
        (drift,) = world.drifts()
        assert drift.displacement_mm == pytest.approx(5.0, abs=1e-9)
        assert drift.rotation_change_rad == 0.0


def test_a_visual_world_has_the_table_and_the_planned_colours():
    kept_worlds.release_all()
    coloured = plan({**cuboid(0, 0, 12.5, CUBE), "color": [0.1, 0.2, 0.3, 1.0]})
    with _world(coloured, visual=True) as world:
        assert world.client.getBasePositionAndOrientation(world.ground)[0] == (0.0, 0.0, -0.05)
        ((_, _, _, size, _, _, _, rgba),) = world.client.getVisualShapeData(world.ground)
        assert size == pytest.approx((2 * TABLE_HALF_EXTENT_M, 2 * TABLE_HALF_EXTENT_M, 0.1))
        assert rgba == pytest.approx(RENDER_TABLE_RGBA)
        ((_, _, _, size, _, _, _, rgba),) = world.client.getVisualShapeData(world.bodies[0])
        assert size == pytest.approx((0.025, 0.025, 0.025)) and rgba == pytest.approx(
            (0.1, 0.2, 0.3, 1.0)
        )
    with _world(coloured) as world:  # a stability world has no visual shapes at all
        assert world.client.getBasePositionAndOrientation(world.ground)[0] == (0.0, 0.0, -0.05)
        # PyBullet's stand-in for a body without a visual shape: white, not the plan's colour
        assert world.client.getVisualShapeData(world.bodies[0])[0][7] == (1.0, 1.0, 1.0, 1.0)


def test_a_reset_to_the_plan_stills_every_block():
    with _world(STACKED) as world:
        for body in world.bodies:
            world.client.resetBasePositionAndOrientation(body, (0.1, 0.0, 0.3), (0, 0, 0, 1))
            world.client.resetBaseVelocity(body, [0.3, 0.2, 0.1], [1.0, 2.0, 3.0])
        world.reset_to_plan()
        assert [world.client.getBaseVelocity(b) for b in world.bodies] == [
            ((0.0, 0.0, 0.0), (0.0, 0.0, 0.0))
        ] * 2
        assert [d.displacement_mm for d in world.drifts()] == [0.0, 0.0]


def test_a_world_closed_twice_is_kept_once():
    kept_worlds.release_all()
    world = StabilityWorld()
    world.close()
    world.close()
    assert [w.client for w in kept_worlds._IDLE.worlds] == [world.client]


def test_each_settle_keeps_to_the_time_it_is_given():
    # a cube at rest on the table rests after a quarter second: a tenth is all it gets
    assert check_stability(ON_TABLE, max_seconds=0.1).sim_seconds == pytest.approx(0.1)
    for finish in (None, FALL_FINISH):
        with _world(ON_TABLE) as world:
            result = world.settle(stop_when_unstable=False, max_seconds=0.1, finish=finish)
            assert result.stable and result.sim_seconds == pytest.approx(0.1)


def test_a_finish_of_its_own_solver_and_one_step_left_finishes_the_fall():
    solvers: list[tuple[float, int]] = []

    class Recording(StabilityWorld):
        def _step(self, n: int) -> None:
            engine = self.client.getPhysicsEngineParameters()
            solvers.append((engine["fixedTimeStep"], engine["numSolverIterations"]))
            super()._step(n)

    finer = replace(FALL_FINISH, dt=1.0 / 120.0, solver_iterations=30)
    # the fall is seen at the first rest check; one of the finish's steps is left after it
    for finish, left in ((finer, finer.dt), (FALL_FINISH, FALL_FINISH.dt)):
        solvers.clear()
        with Recording() as world:
            for block in TIPS.blocks:
                world.add(block)
            result = world.settle(
                stop_when_unstable=False, max_seconds=CHECK_S + left, finish=finish
            )
        assert result.sim_seconds == pytest.approx(CHECK_S + left)
        calibrated = (PHYSICS.dt, PHYSICS.solver_iterations)
        assert solvers == [calibrated, (finish.dt, finish.solver_iterations)]


class _Steps:
    """Counts the physics steps of every stability world."""

    def __init__(self, monkeypatch):
        self.steps = 0
        counter = self

        class Counted(physics.StabilityWorld):  # type: ignore[misc, valid-type]
            def _step(self, n: int) -> None:
                counter.steps += n
                super()._step(n)

        monkeypatch.setattr(physics, "StabilityWorld", Counted)


def test_the_prefix_check_skips_the_full_plan_unless_asked(monkeypatch):
    steps = _Steps(monkeypatch)
    # the post stands alone: the whole plan (which tips) is skipped by default
    assert check_stable_in_order(TIPS) is True
    assert check_stable_in_order(TIPS, skip_full=False) is False
    # a falling prefix before the last block: stopped at the first rest check
    steps.steps = 0
    assert check_stable_in_order(plan(TIPPING[0]), skip_full=False) is True
    post_alone = steps.steps
    steps.steps = 0
    third = plan(*TIPPING, cuboid(80, 0, 12.5, CUBE))
    assert check_stable_in_order(third) is False
    assert steps.steps == post_alone + CHECK_STEPS
    assert check_stable_in_order(STACKED, skip_full=False) is True
    assert check_stable_in_order(third, falls=[False, True, False]) is False


def test_the_prefix_check_takes_plans_up_to_its_bound():
    tower = [cuboid(40 * k, 0, 12.5, CUBE) for k in range(MAX_PREFIX_CHECK_BLOCKS + 1)]
    assert check_stable_in_order(plan(*tower[:-1]), proven=[True] * 60) is True
    assert check_stable_in_order(plan(*tower), proven=[True] * 61) is None


def test_blocks_get_the_worlds_friction_and_restitution_and_their_planned_turn():
    kept_worlds.release_all()
    params = replace(PHYSICS, lateral_friction=0.9, restitution=0.5)
    turned = plan(cuboid(0, 0, 12.5, CUBE, yaw=30), cuboid(40, 0, 12.5, CUBE))
    with _world(turned, params=params) as world:
        # the second cube shares the first one's shape: its margin is set once, not its surface
        for body in (world.ground, *world.bodies):
            info = world.client.getDynamicsInfo(body, -1)
            assert (info[1], info[5]) == (0.9, 0.5)
        assert [world.client.getDynamicsInfo(b, -1)[7] for b in world.bodies] == [
            PHYSICS.spinning_friction
        ] * 2
        orientation = world.client.getBasePositionAndOrientation(world.bodies[0])[1]
        half = math.radians(15.0)
        assert orientation == pytest.approx((0.0, 0.0, math.sin(half), math.cos(half)))


def test_a_visual_cylinder_has_its_radius_and_height():
    kept_worlds.release_all()
    with _world(plan(cylinder(0, 0, 20, 10, 40)), visual=True) as world:
        ((_, _, _, size, *_),) = world.client.getVisualShapeData(world.bodies[0])
        assert size == pytest.approx((0.04, 0.01, 0.0))  # PyBullet's order: height, radius


def test_the_solvers_velocity_tolerance_is_the_worlds_own():
    # a step's solver passes end at this velocity error: 1e-6 m/s settles other poses than
    # 1e-7 m/s; a world of 1e-7 after one of 1e-6 (the same client) is as a fresh one
    tower = plan(*[cuboid(4.0 * i, 0, 25 + 50 * i, POST) for i in range(5)])

    def poses(params):
        with _world(tower, params=params) as world:
            world._step(60)
            return [world.client.getBasePositionAndOrientation(b) for b in world.bodies]

    kept_worlds.release_all()
    calibrated = poses(PHYSICS)
    loose = poses(replace(PHYSICS, solver_residual_m_s=1e-6))
    assert loose != calibrated
    moved = [math.dist(p[0], q[0]) for p, q in zip(loose, calibrated, strict=True)]
    assert 0.0 < max(moved) < 1e-4
    assert poses(PHYSICS) == calibrated
