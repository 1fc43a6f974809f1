"""The protective stop: a forced collision stops the arm, and blocks stay where they were."""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation
from tests.plans import cuboid, plan

from idfra.blocks import Shape, load_blockset
from idfra.bullet import pybullet
from idfra.check import check_plan
from idfra.config import PHYSICS, PROTECTIVE_STOP_FORCE_N
from idfra.reach import reorder
from idfra.sim.executor import Build, BuildOptions, execute_plan
from idfra.sim.primitives import Arm
from idfra.sim.protective import ProtectiveStop
from idfra.sim.robot import MotionStatus, UR5e
from idfra.sim.suction import Suction
from idfra.sim.tasks import tasks_from_plan
from idfra.sim.world import BlockSpec, World, pose_matrix

CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))
CUBE_WEIGHT_N = 0.025**3 * PHYSICS.density_kg_m3 * -PHYSICS.gravity  # its weight (N)


def _arm(world: World, limit_n: float) -> Arm:
    robot = UR5e(world)
    suction = Suction(world, robot)
    robot.guard = ProtectiveStop(world, robot.body, lambda: suction.held, force_limit_n=limit_n)
    return Arm(world, robot, suction)


def _press_down_on_a_cube(limit_n: float) -> tuple[Arm, int, np.ndarray, object]:
    """Pick a cube and drive it down, fast, onto a cube standing on the table."""
    world = World()
    arm = _arm(world, limit_n)
    held = world.add_block(CUBE, (0.12, -0.55, 0.0125), np.eye(3))
    struck = world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
    world.settle(max_seconds=0.3)
    assert arm.pick(0, held)
    grip = arm.believed_grip()
    assert grip is not None
    above = pose_matrix((0.0, -0.5, 0.08), np.eye(3))
    assert arm.line(above, 0, "above", attached=grip).status.ok
    before = world.pose(struck)
    through = pose_matrix((0.0, -0.5, 0.0), np.eye(3))  # into the cube and the table
    outcome = arm.line(through, 0, "press", attached=grip, speed=0.3)
    return arm, struck, before, outcome


@pytest.fixture
def stopped() -> Iterator[tuple[Arm, int, np.ndarray, object]]:
    made = _press_down_on_a_cube(PROTECTIVE_STOP_FORCE_N)
    yield made
    made[0].world.close()


def test_a_forced_collision_trips_the_stop_and_moves_nothing_far(stopped):
    arm, struck, before, outcome = stopped
    assert outcome.status is MotionStatus.PROTECTIVE_STOP
    assert outcome.detail.startswith("contact force ") and outcome.detail.endswith(
        " N above the 150 N limit"
    )
    assert [(e.type, e.block) for e in arm.events] == [("protective_stop", 0)]
    assert arm.events[0].detail.startswith("press: contact force ")
    moved = np.linalg.norm(arm.world.pose(struck)[:3, 3] - before[:3, 3])
    assert moved < 0.003
    # once stopped, every motion is refused where the arm stands, and logged no more
    tip = arm.robot.tip_pose()
    again = arm.line(pose_matrix((0.1, -0.5, 0.2), np.eye(3)), 0, "away")
    assert again.status is MotionStatus.PROTECTIVE_STOP and again.steps == 0
    assert len(arm.events) == 1
    assert np.linalg.norm(arm.robot.tip_pose()[:3, 3] - tip[:3, 3]) < 0.002


def test_below_its_limit_the_stop_lets_the_arm_push_on():
    arm, _, _, outcome = _press_down_on_a_cube(1e9)
    try:
        assert outcome.status is not MotionStatus.PROTECTIVE_STOP
        assert arm.robot.guard is not None and arm.robot.guard.tripped is None
        assert arm.robot.guard.peak_force_n > PROTECTIVE_STOP_FORCE_N
        assert [e.type for e in arm.events if e.type == "protective_stop"] == []
    finally:
        arm.world.close()


ARCH = plan(
    cuboid(-37.5, 0, 25, (25, 25, 50), name="left"),
    cuboid(37.5, 0, 25, (25, 25, 50), name="right"),
    cuboid(0, 0, 62.5, (100, 25, 25), name="lintel"),
    cuboid(0, 0, 25, (25, 25, 50), name="infill"),
)


@pytest.mark.slow
def test_the_arch_infill_without_path_checks_ends_in_a_protective_stop():
    tasks, missing = tasks_from_plan(ARCH, load_blockset("printed"))
    build = Build(tasks, 0)
    build.arm.paths = None  # a forced collision: the arm drives the infill into the lintel
    try:
        result = build.run(missing)
    finally:
        build.close()
    assert result.success is False
    assert [(e.type, e.block) for e in result.events] == [("protective_stop", 3)]
    assert [b.ok for b in result.blocks] == [True, True, True, False]
    assert max(b.error_mm for b in result.blocks[:3]) < 3.0  # moved a few mm at most


@pytest.mark.slow
def test_the_arch_infill_is_refused_before_it_moves_and_the_suggested_order_builds():
    blockset = load_blockset("printed")
    result = execute_plan(ARCH, blockset, seed=0, record=False)
    assert result.success is False
    assert [(e.type, e.block) for e in result.events] == [("no_clear_path", 3)]
    assert result.events[0].detail.startswith("lower onto the target: the held block would come")
    assert [b.ok for b in result.blocks] == [True, True, True, False]
    assert max(b.error_mm for b in result.blocks[:3]) < 1.0
    report = check_plan(ARCH, blockset, stability="statics").report
    assert report.suggested_order == [0, 1, 3, 2]
    built = execute_plan(reorder(ARCH, report.suggested_order), blockset, seed=0, record=False)
    assert built.success is True and built.events == []


SLAB = plan(cuboid(0, 0, None, (200, 100, 20), name="ground"))  # the jungle's ground slab


@pytest.mark.parametrize("seed", [3, 4, 7])
def test_the_cup_touches_a_block_down_well_below_the_force_limit(seed):
    # at 0.12 m/s each of these touches comes over 10 N (in the jungle builds: up to 193 N)
    tasks, _ = tasks_from_plan(SLAB, load_blockset("jungle"))
    build = Build(tasks, seed, options=BuildOptions(pose_noise_mm=4.0))
    try:
        picked = build.arm.pick(0, build.bodies[0])
        assert picked and build.guard.tripped is None
        assert build.guard.peak_force_n < 10.0
    finally:
        build.close()


class _ScriptedStop(ProtectiveStop):
    """The stop fed a given sequence of summed contact forces, one per check, instead of
    PyBullet's contact points (its averaging and limit are what is under test)."""

    def __init__(self, world: World, forces: list[tuple[float, float, float]], **options):
        self.samples = iter(forces)
        self.read = 0
        super().__init__(world, -1, lambda: None, **options)

    def contact_force(self) -> tuple[float, float, float]:
        self.read += 1
        return next(self.samples)


def _peaks(stop: _ScriptedStop, checks: int) -> list[float]:
    """The peak averaged force after each of ``checks`` checks (one per 2 physics steps)."""
    peaks = []
    for _ in range(checks):
        stop.world.step(2)
        peaks.append(round(stop.peak_force_n, 9))
    return peaks


def test_the_stop_averages_the_force_vector_over_its_last_five_checks():
    # 0.02 s of checks every 2 steps of 1/480 s: 4.8, so 5 samples. |(150, 200, 600)| = 650
    with World() as world:
        stop = _ScriptedStop(
            world, [(0.0, 0.0, 0.0)] * 5 + [(150.0, 200.0, 600.0)] * 6, force_limit_n=1e9
        )
        assert _peaks(stop, 11) == [0.0] * 5 + [130.0, 260.0, 390.0, 520.0, 650.0, 650.0]
        assert stop.read == 11 and stop.tripped is None


def test_a_push_against_the_last_ones_takes_away_from_their_average():
    # -100 then +600 in x: (-100 + 600) / 2 = 250 (not 350: vectors, not magnitudes); the
    # sixth check drops the -100
    with World() as world:
        stop = _ScriptedStop(world, [(-100.0, 0.0, 0.0)] + [(600.0, 0.0, 0.0)] * 5)
        stop.force_limit_n = 1e9
        assert _peaks(stop, 6) == [100.0, 250.0, 366.666666667, 425.0, 460.0, 600.0]


def test_a_window_before_it_fills_averages_what_it_has():
    with World() as world:
        stop = _ScriptedStop(world, [(0.0, 0.0, 500.0)] + [(0.0, 0.0, 0.0)] * 3, force_limit_n=1e9)
        _peaks(stop, 4)
        assert stop.peak_force_n == 500.0  # one sample: the sample itself


def test_the_stop_trips_above_its_limit_and_stays_tripped_without_reading_more():
    with World() as world:
        stop = _ScriptedStop(world, [(0.0, 0.0, 0.0)] * 4 + [(0.0, 0.0, 760.0)])
        _peaks(stop, 8)  # the checks after the fifth read nothing
        assert stop.tripped == "contact force 152 N above the 150 N limit"
        assert stop.read == 5 and stop.peak_force_n == 152.0


@pytest.mark.parametrize(("push_n", "trips"), [(740.0, False), (750.0, False), (755.0, True)])
def test_the_limit_itself_does_not_trip(push_n, trips):
    # averaged over 5 checks: 148, 150 (the limit: not above it), 151 N
    with World() as world:
        stop = _ScriptedStop(
            world, [(0.0, 0.0, 0.0)] * 4 + [(0.0, 0.0, push_n)] * 1 + [(0.0, 0.0, 0.0)] * 3
        )
        _peaks(stop, 8)
        assert (stop.tripped is not None) is trips
        assert stop.peak_force_n == push_n / 5


def test_with_a_coarse_time_step_the_window_is_one_check():
    # checks 2 x 0.02 s apart: a 0.02 s window holds less than one, so each check stands alone
    with World(replace(PHYSICS, dt=0.02)) as world:
        stop = _ScriptedStop(world, [(0.0, 0.0, 100.0), (0.0, 0.0, 0.0), (0.0, 0.0, 140.0)])
        assert _peaks(stop, 3) == [100.0, 100.0, 140.0] and stop.tripped is None


def test_the_force_on_a_resting_cube_is_its_weight_from_the_table():
    with World() as world:
        lower = world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
        upper = world.add_block(CUBE, (0.0, -0.5, 0.0375), np.eye(3))
        world.step(240)
        # the arm and the block it holds: forces between the two do not count
        stop = ProtectiveStop(world, lower, lambda: upper)
        fx, fy, fz = stop.contact_force()
        assert fz == pytest.approx(2 * CUBE_WEIGHT_N, rel=1e-3)
        # friction's residue
        assert abs(fx) < 0.02 * CUBE_WEIGHT_N and abs(fy) < 0.02 * CUBE_WEIGHT_N
        alone = ProtectiveStop(world, upper, lambda: None)
        # from the lower cube
        assert alone.contact_force()[2] == pytest.approx(CUBE_WEIGHT_N, rel=1e-3)


def test_a_sliding_cube_feels_its_weight_and_the_friction_against_its_slide():
    # sliding on the table (μ = 0.5 x 0.5): the table's normal force w and friction μ w
    # across it, summed over the contact points: |f| = w sqrt(1 + μ²)
    mu = PHYSICS.lateral_friction**2
    with World() as world:
        cube = world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
        world.step(240)
        pybullet.resetBaseVelocity(
            cube, [0.3, 0.4, 0.0], [0.0, 0.0, 0.0], physicsClientId=world.cid
        )
        world.step(1)
        force = np.array(ProtectiveStop(world, cube, lambda: None).contact_force())
        assert float(np.linalg.norm(force)) == pytest.approx(
            CUBE_WEIGHT_N * (1 + mu**2) ** 0.5, rel=1e-3
        )
        assert np.linalg.norm(force[:2]) == pytest.approx(mu * CUBE_WEIGHT_N, rel=1e-3)
        slide = np.array([0.3, 0.4]) / 0.5
        assert force[:2] / np.linalg.norm(force[:2]) == pytest.approx(-slide, abs=1e-3)
        assert force[2] == pytest.approx(CUBE_WEIGHT_N, rel=1e-3)


def test_friction_opposes_the_slide_whichever_body_was_made_first():
    # the watched cube made before the cube it slides on (on the table above: after it)
    mu = PHYSICS.lateral_friction**2
    with World() as world:
        upper = world.add_block(CUBE, (0.0, -0.5, 0.0375), np.eye(3))
        world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
        world.step(240)
        pybullet.resetBaseVelocity(
            upper, [0.3, 0.4, 0.0], [0.0, 0.0, 0.0], physicsClientId=world.cid
        )
        world.step(1)
        force = np.array(ProtectiveStop(world, upper, lambda: None).contact_force())
        assert np.linalg.norm(force[:2]) == pytest.approx(mu * CUBE_WEIGHT_N, rel=0.05)
        slide = np.array([0.3, 0.4]) / 0.5
        assert force[:2] / np.linalg.norm(force[:2]) == pytest.approx(-slide, abs=1e-3)


def test_a_neighbour_touching_a_side_at_rest_adds_no_force():
    with World() as world:
        cube = world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
        beside = world.add_block(CUBE, (0.025, -0.5, 0.0125), np.eye(3))
        world.step(240)
        touching = pybullet.getContactPoints(bodyA=cube, bodyB=beside, physicsClientId=world.cid)
        assert len(touching) == 4  # the side faces touch, pushing nothing
        force = ProtectiveStop(world, cube, lambda: None).contact_force()
        assert force == pytest.approx((0.0, 0.0, CUBE_WEIGHT_N), abs=1e-6)


def test_the_arm_and_held_pair_is_passed_over_wherever_pybullet_lists_it():
    # the upper cube made first: the lower one's contacts list it before the table's
    with World() as world:
        upper = world.add_block(CUBE, (0.0, -0.5, 0.0375), np.eye(3))
        lower = world.add_block(CUBE, (0.0, -0.5, 0.0125), np.eye(3))
        world.step(240)
        others = [p[2] for p in pybullet.getContactPoints(bodyA=lower, physicsClientId=world.cid)]
        assert others[0] == upper and world.table in others
        force = ProtectiveStop(world, lower, lambda: upper).contact_force()
        assert force[2] == pytest.approx(2 * CUBE_WEIGHT_N, rel=1e-3)


def test_a_cube_held_on_a_slope_by_friction_feels_its_weight_alone():
    # 30° about (1, 1, 0) with μ = 1: the slope's normal force and friction together hold
    # the cube's weight; PyBullet's friction directions there have every component but the
    # first direction's x
    tilt = Rotation.from_rotvec(np.array([1.0, 1.0, 0.0]) / np.sqrt(2.0) * np.radians(30.0))
    normal = tilt.apply([0.0, 0.0, 1.0])
    with World() as world:
        cid = world.cid
        slab = pybullet.createCollisionShape(
            pybullet.GEOM_BOX, halfExtents=[0.1, 0.1, 0.01], physicsClientId=cid
        )
        centre = np.array([0.0, -0.5, 0.2])
        slope = pybullet.createMultiBody(
            0.0, slab, -1, list(centre), list(tilt.as_quat()), physicsClientId=cid
        )
        pybullet.changeDynamics(slope, -1, lateralFriction=2.0, physicsClientId=cid)
        at = centre + normal * 0.0225
        cube = world.add_block(CUBE, tuple(at), tilt.as_matrix())
        world.step(240)
        assert np.linalg.norm(world.pose(cube)[:3, 3] - at) < 1e-4  # it stays
        points = pybullet.getContactPoints(bodyA=cube, physicsClientId=cid)
        friction = sum(np.array(p[11]) * p[10] + np.array(p[13]) * p[12] for p in points)
        assert np.linalg.norm(friction) == pytest.approx(0.5 * CUBE_WEIGHT_N, rel=1e-2)
        force = ProtectiveStop(world, cube, lambda: None).contact_force()
        assert force == pytest.approx((0.0, 0.0, CUBE_WEIGHT_N), abs=1e-3 * CUBE_WEIGHT_N)
