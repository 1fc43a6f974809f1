import numpy as np
import pytest

from idfra.baseline import first_unstable
from idfra.blocks import Shape, load_blockset
from idfra.check import check_plan
from idfra.config import CHECK_TOL_MM, CHECK_TOL_RAD, PHYSICS, PLACE_TOL_MM, PLACE_TOL_RAD
from idfra.physics import (
    CHECK_TOLERANCE,
    PLACE_TOLERANCE,
    BlockDrift,
    StabilityWorld,
    check_stability,
    check_stable_in_order,
)
from idfra.plan import AssemblyPlan
from idfra.sim.world import BlockSpec, World
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)


def test_resting_cube_is_stable():
    result = check_stability(plan(cuboid(0, 0, 12.5, CUBE)))
    assert result.stable and result.max_displacement_mm < 1.0


def test_cube_past_its_supports_edge_falls():
    result = check_stability(plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE)))
    assert not result.stable
    assert result.drifts[1].displacement_mm > 10


def leaning_cube(offset: float) -> AssemblyPlan:
    """A cube ``offset`` mm out on a cube, leaning on a 40 mm post beside it: statics holds it
    at its planned pose up to 17.5 mm out (friction at its base carries the post's push)."""
    return plan(
        cuboid(0, 0, 12.5, CUBE),
        cuboid(offset + 25, 0, 20, (25, 25, 40)),
        cuboid(offset, 0, 37.5, CUBE),
    )


def test_a_cube_that_turns_a_few_degrees_to_wedge_against_a_post_does_not_stand():
    held = check_stability(leaning_cube(17.0))
    assert held.stable
    assert held.drifts[2].rotation_change_rad < CHECK_TOL_RAD / 5
    wedged = check_stability(leaning_cube(18.0))
    assert not wedged.stable
    cube = wedged.drifts[2]
    # it came to rest a few degrees off its pose: within Blox-Net's tolerance, not the check's
    assert CHECK_TOL_RAD < cube.rotation_change_rad < PLACE_TOL_RAD
    assert cube.displacement_mm < CHECK_TOL_MM
    assert cube.within(PLACE_TOLERANCE)
    # Blox-Net's check (the baseline) keeps its own 10 mm / 0.1 rad and lets it stand
    assert first_unstable(leaning_cube(18.0)) is None
    assert first_unstable(leaning_cube(22.0)) is not None


def test_a_drift_is_within_a_tolerance_only_in_both_distance_and_turn():
    assert BlockDrift(CHECK_TOL_MM, CHECK_TOL_RAD).within(CHECK_TOLERANCE)
    assert not BlockDrift(CHECK_TOL_MM + 0.01, 0.0).within(CHECK_TOLERANCE)
    assert not BlockDrift(0.0, CHECK_TOL_RAD + 0.001).within(CHECK_TOLERANCE)
    assert BlockDrift(PLACE_TOL_MM, PLACE_TOL_RAD).within(PLACE_TOLERANCE)
    assert not BlockDrift(PLACE_TOL_MM, PLACE_TOL_RAD + 0.001).within(PLACE_TOLERANCE)


def test_counterweighted_cantilever_is_stable_but_not_in_order():
    # a beam sticking out over a pillar falls until both counterweights are on it: its centre
    # of mass is 20 mm out, 13 mm with one cube, 8.3 mm (inside the 12.5 mm pillar) with two
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(20, 0, 62.5, (100, 25, 25)),
        cuboid(-15, 0, 87.5, (25, 25, 25)),
        cuboid(-15, 0, 112.5, (25, 25, 25)),
    )
    full = check_stability(blocks)
    assert full.stable and full.max_displacement_mm < 1.0
    assert check_stable_in_order(blocks, skip_full=False) is False


def test_check_report_flags_missing_and_unstable():
    giraffe = load_blockset("giraffe")
    result = check_plan(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE), cuboid(60, 60, 5, (33, 33, 10))),
        giraffe,
    ).report
    assert result.missing_blocks == ["33x33x10-cuboid_1"]
    assert result.stable is False and result.stable_in_order is False and not result.ok
    assert result.blocks[2].instance is None
    assert result.blocks[0].instance == "25x25x25-cuboid_1"


def test_prefixes_proven_by_statics_are_not_simulated():
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, (25, 25, 25)),
        cuboid(-10, 0, 112.5, (25, 25, 25)),
    )
    assert check_stable_in_order(blocks, skip_full=False) is False
    assert check_stable_in_order(blocks, skip_full=False, proven=[True] * 4) is True
    assert check_stable_in_order(blocks, skip_full=False, proven=[True, False, True, True]) is False


# --- the contact model, calibrated against rigid statics ---------------------------------
def _tower(shift_mm: float):
    return plan(*[cuboid(i * shift_mm, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)])


def test_a_five_column_tower_tips_within_a_third_of_a_millimetre_of_rigid_statics():
    # rigid statics: the four columns above the first have their centre 2 shifts out, so the
    # tower tips at a 5.0 mm shift (PyBullet's default contacts tipped it at 4.4 mm)
    assert check_stability(_tower(4.75)).stable
    assert not check_stability(_tower(5.25)).stable


def test_overhangs_tip_where_their_centre_of_mass_passes_the_edge():
    post = (25, 25, 50)
    for top in (CUBE, (50, 25, 25)):  # a cube and a slab on a post, 12.5 mm to its edge
        assert check_stability(plan(cuboid(0, 0, 25, post), cuboid(12.25, 0, 62.5, top))).stable
        assert not check_stability(plan(cuboid(0, 0, 25, post), cuboid(12.75, 0, 62.5, top))).stable


def test_a_cylinder_on_a_cube_tips_at_the_cubes_edge():
    # a rounded contact edge (PyBullet's 1 mm margin) tipped it 1.25 mm early
    on_cube = [cuboid(0, 0, 12.5, CUBE)]
    assert check_stability(plan(*on_cube, cylinder(12.2, 0, 45, 20, 40))).stable
    assert not check_stability(plan(*on_cube, cylinder(12.8, 0, 45, 20, 40))).stable


def test_the_stability_world_gets_the_calibrated_contact_model():
    with StabilityWorld() as stability:
        engine = stability.client.getPhysicsEngineParameters()
        assert engine["numSolverIterations"] == PHYSICS.solver_iterations
        assert engine["fixedTimeStep"] == PHYSICS.dt
        block = stability.add(plan(cuboid(0, 0, 12.5, CUBE)).blocks[0])
        for body in (block, stability.ground):
            info = stability.client.getDynamicsInfo(body, -1)
            assert info[5] == PHYSICS.restitution
            assert info[-1] == pytest.approx(PHYSICS.collision_margin_m)


def test_the_robot_world_gets_the_same_contact_model():
    with World() as robot_world:
        engine = robot_world.client.getPhysicsEngineParameters()
        assert engine["numSolverIterations"] == PHYSICS.solver_iterations
        assert engine["fixedTimeStep"] == PHYSICS.dt
        block = robot_world.add_block(
            BlockSpec(Shape.CUBOID, (0.025,) * 3), (0, -0.5, 0.0125), np.eye(3)
        )
        for body in (block, robot_world.table):
            info = robot_world.client.getDynamicsInfo(body, -1)
            assert info[5] == PHYSICS.restitution
            assert info[-1] == pytest.approx(PHYSICS.collision_margin_m)


def test_a_pooled_world_starts_empty_and_simulates_as_a_fresh_one():
    tower = _tower(4.0)
    with StabilityWorld() as world:
        client = world.client.id
    first = check_stability(tower)
    with StabilityWorld() as world:
        assert world.client.id == client  # reused, not connected anew
        assert world.client.getNumBodies() == 1  # the ground only: the pool reset it
    again = check_stability(tower)
    assert again.drifts == first.drifts and again.sim_seconds == first.sim_seconds
