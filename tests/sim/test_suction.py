"""The suction cup: attaching keeps the block where it is, relative to the tip."""

from __future__ import annotations

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.bullet import pybullet
from idfra.config import SUCTION, SuctionParams
from idfra.inventory import yaw_matrix
from idfra.sim.kinematics import rotation_angle
from idfra.sim.robot import UR5e, down_orientation
from idfra.sim.suction import GripLoad, LoadWindow, Suction
from idfra.sim.world import BlockSpec, World, pose_matrix


def test_attach_keeps_the_blocks_pose_relative_to_the_tip():
    with World() as world:
        robot = UR5e(world)
        suction = Suction(world, robot)
        spec = BlockSpec(Shape.CUBOID, (0.05, 0.025, 0.025))
        body = world.add_block(spec, (0.1, -0.6, 0.0125), yaw_matrix(40.0))
        world.settle(max_seconds=0.3)
        above = pose_matrix((0.105, -0.598, 0.06), down_orientation(0.2))
        assert robot.move_line(above).status.ok
        touch = pose_matrix((0.105, -0.598, 0.01), down_orientation(0.2))
        outcome = robot.move_line(touch, speed=0.1, stop=lambda: suction.touching() is not None)
        assert outcome.status == "stopped"
        before = world.pose(body)
        assert suction.activate() == body
        world.step(20)
        after = world.pose(body)
        assert np.linalg.norm(after[:3, 3] - before[:3, 3]) < 5e-4
        assert rotation_angle(after[:3, :3], before[:3, :3]) < np.radians(0.5)
        grip = suction.held_offset()
        lifted = robot.tip_pose()
        lifted[2, 3] += 0.1
        lifted[:3, :3] = down_orientation(1.2)
        assert robot.move_line(lifted).status.ok
        assert suction.check_grasp(tol_m=1e-3)
        offset = suction.held_offset()
        assert rotation_angle(offset[:3, :3], grip[:3, :3]) < np.radians(0.5)
        assert world.pose(body)[2, 3] > 0.09


def _touch_and_grip(
    suction_params, offset_m=(0.0, 0.0), dims=(0.05, 0.025, 0.025), shape=Shape.CUBOID
):
    """A block on the table, the cup touching its top face (offset from its centre)."""
    world = World()
    robot = UR5e(world)
    suction = Suction(world, robot, suction_params)
    spec = BlockSpec(shape, dims)
    body = world.add_block(spec, (0.0, -0.5, dims[2] / 2), yaw_matrix(0.0))
    world.settle(max_seconds=0.3)
    top = np.array([offset_m[0], -0.5 + offset_m[1], dims[2]])
    hover = pose_matrix(top + np.array([0.0, 0.0, 0.04]), down_orientation(0.0))
    assert robot.move_line(hover).status.ok
    touch = pose_matrix(top - np.array([0.0, 0.0, 0.01]), down_orientation(0.0))
    robot.move_line(touch, speed=0.1, stop=lambda: suction.touching() is not None)
    return world, robot, suction, body, suction.activate(body)


def test_cup_refuses_a_block_heavier_than_its_rating():
    world, _, suction, _, held = _touch_and_grip(SuctionParams(rated_force_n=0.2))
    world.close()
    assert held is None and "weighs 0.3 N" in suction.refused


def test_cup_refuses_a_grip_whose_weight_moment_it_could_not_carry():
    # a 200x100x20 mm slab weighs 3.92 N: its pull leaves 1 - 3.92 / 15 of the 0.06 N m,
    # 0.0443 N m, which its weight reaches 11.3 mm off its centre
    slab = (0.2, 0.1, 0.02)
    world, _, suction, _, held = _touch_and_grip(SUCTION, (0.012, 0.0), dims=slab)
    world.close()
    assert held is None
    assert "0.047 N m exceeds the 0.044 N m the cup holds under a 3.9 N pull" in suction.refused
    world, _, suction, body, held = _touch_and_grip(SUCTION, (0.010, 0.0), dims=slab)
    world.close()
    assert held == body and suction.refused is None


def test_cup_over_the_face_edge_does_not_seal():
    # a 25 mm face: 10 mm off centre leaves 2.5 mm to the edge, less than the 8 mm radius
    world, _, suction, _, held = _touch_and_grip(SUCTION, (0.0, 0.010))
    world.close()
    assert held is None and "over the face's edge" in suction.refused


def test_cup_drops_a_block_when_acceleration_exceeds_its_rating():
    # holds the 0.31 N block at rest, not while the arm accelerates it upwards
    world, robot, suction, body, held = _touch_and_grip(SuctionParams(rated_force_n=0.33))
    assert held == body
    lifted = robot.tip_pose()
    lifted[2, 3] += 0.15
    robot.move_line(lifted)
    world.close()
    assert suction.held is None and "pull" in suction.dropped


def test_cup_holds_a_light_block_through_a_fast_transit():
    world, robot, suction, body, held = _touch_and_grip(SUCTION)
    far = robot.tip_pose()
    far[:3, 3] += [0.2, -0.1, 0.15]
    robot.move_line(far)
    world.close()
    assert held == body and suction.held == body and suction.dropped is None


# --- the rating's three limits and the averaging window, exactly -------------------------
AXIS = np.array([0.0, 0.0, -1.0])  # out of a cup facing down, into the block


def _load(force, moment=(0.0, 0.0, 0.0)):
    return GripLoad.of(np.asarray(force, float), np.asarray(moment, float), AXIS, 15.0)


def test_a_pure_pull_drops_just_above_the_rated_force():
    held = _load((0.0, 0.0, 15.0))  # the weight pulls the block down, out of the cup
    assert (held.pull, held.shear, held.moment, held.share) == (15.0, 0.0, 0.0, 0.0)
    assert not held.exceeds(SUCTION)
    assert _load((0.0, 0.0, 15.01)).exceeds(SUCTION)


def test_shear_is_held_to_its_rating_scaled_by_what_the_pull_leaves():
    # no pull: the full 7.5 N of shear
    assert not _load((7.5, 0.0, 0.0)).exceeds(SUCTION)
    assert _load((7.51, 0.0, 0.0)).exceeds(SUCTION)
    # a 5 N pull leaves 2/3 of the hold: 5 N of shear
    pulled = _load((0.0, 5.0, 5.0))
    assert pulled.pull == 5.0 and pulled.shear == 5.0
    assert abs(pulled.share - 2.0 / 3.0) < 1e-12
    assert not _load((0.0, 4.99, 5.0)).exceeds(SUCTION)
    assert _load((0.0, 5.01, 5.0)).exceeds(SUCTION)
    # a push adds to the hold: 3 N of push gives 1.2 x 7.5 = 9 N of shear
    pushed = _load((8.9, 0.0, -3.0))
    assert pushed.pull == 0.0 and abs(pushed.share - 1.2) < 1e-12
    assert not pushed.exceeds(SUCTION)
    assert _load((9.1, 0.0, -3.0)).exceeds(SUCTION)


def test_the_moment_is_held_to_its_rating_scaled_like_the_shear():
    assert not _load((0.0, 0.0, 0.0), (0.06, 0.0, 0.0)).exceeds(SUCTION)
    assert _load((0.0, 0.0, 0.0), (0.0, 0.0601, 0.0)).exceeds(SUCTION)
    # half the rated pull leaves half the moment: 0.03 N m
    assert not _load((0.0, 0.0, 7.5), (0.0299, 0.0, 0.0)).exceeds(SUCTION)
    assert _load((0.0, 0.0, 7.5), (0.0301, 0.0, 0.0)).exceeds(SUCTION)
    assert _load((0.0, 0.0, 0.0), (0.03, 0.04, 0.0)).moment == 0.05


def test_the_window_judges_the_mean_of_its_last_samples_once_full():
    window = LoadWindow(3)
    zero = np.zeros(3)
    assert window.add(np.array([30.0, 0.0, 0.0]), zero) is None  # not full: not judged
    assert window.add(np.array([0.0, 0.0, 0.0]), zero) is None
    force, moment = window.add(np.array([0.0, 3.0, 0.0]), np.array([0.0, 0.0, 0.3]))
    assert np.allclose(force, [10.0, 1.0, 0.0]) and np.allclose(moment, [0.0, 0.0, 0.1])
    # the spike leaves the window: the mean of the last three only
    force, _ = window.add(np.array([0.0, 0.0, 6.0]), zero)
    assert np.allclose(force, [0.0, 1.0, 2.0])
    window.clear()
    assert window.add(np.array([1.0, 0.0, 0.0]), zero) is None


def test_the_cups_window_spans_its_rated_averaging_time():
    with World() as world:
        suction = Suction(world, UR5e(world))
        # 0.05 s at one sample every 3 steps of 1/480 s
        assert suction._loads.size == 8
        assert suction.params.load_window_s == 0.05


# --- refusals, re-grips and releases ------------------------------------------------------
def test_cup_refuses_a_weight_whose_moment_about_it_exceeds_the_rating():
    # a 0.31 N slab gripped 15 mm from its centre: 0.0046 N m
    world, _, suction, body, held = _touch_and_grip(
        SuctionParams(rated_moment_nm=0.004), (0.015, 0)
    )
    world.close()
    assert held is None
    assert suction.refused == (
        "the weight's moment 0.005 N m exceeds the 0.004 N m the cup holds under a 0.3 N pull"
    )
    world, _, suction, body, held = _touch_and_grip(
        SuctionParams(rated_moment_nm=0.005), (0.015, 0)
    )
    world.close()
    assert held == body and suction.refused is None


def test_refusals_say_how_far_off_the_face_and_how_heavy():
    world, _, suction, _, _ = _touch_and_grip(SUCTION, (0.0, 0.010))
    world.close()
    assert (
        suction.refused == "the cup sits 10.0 mm off the face centre, 5.5 mm over the face's edge"
    )
    world, _, suction, _, _ = _touch_and_grip(SuctionParams(rated_force_n=0.2))
    world.close()
    assert suction.refused == "the block weighs 0.3 N, the cup holds 0.2 N"


def test_a_round_top_face_leaves_less_room_off_its_diagonal_than_a_square_one():
    # 5.1 mm off centre along the diagonal of a 25 mm top face: 7.4 mm to a round edge,
    # 8.9 mm to a square one; the cup's radius is 8 mm
    cube = (0.025, 0.025, 0.025)
    world, _, suction, _, held = _touch_and_grip(SUCTION, (0.0036, 0.0036), cube, Shape.CYLINDER)
    world.close()
    assert held is None
    assert suction.refused == "the cup sits 5.1 mm off the face centre, 0.6 mm over the face's edge"
    world, _, suction, body, held = _touch_and_grip(SUCTION, (0.0036, 0.0036), cube)
    world.close()
    assert held == body and suction.refused is None


def test_a_cup_that_holds_keeps_its_block_and_grips_nothing_else():
    world, robot, suction, body, held = _touch_and_grip(SUCTION)
    assert held == body
    assert [(r.suction, r.body) for r in robot.log] == [(None, None), (None, None), ("on", body)]
    assert suction.touching() is None  # the cup and its block no longer collide
    assert suction.activate() == body and suction.activate(body + 7) == body
    assert len(robot.log) == 3  # no second grip
    lifted = robot.tip_pose()
    lifted[2, 3] += 0.1
    assert robot.move_line(lifted).status.ok
    # carried freely: the weight (0.31 N) and the lift pull along the axis, barely across
    assert 0.3 < suction.peak_pull_n < 0.6
    assert suction.peak_shear_n < 0.2 and suction.peak_moment_nm < 0.005
    assert suction.check_grasp() and suction.dropped is None
    suction.release()
    assert (suction.held, suction.grip, suction.constraint) == (None, None, None)
    assert [(r.suction, r.body) for r in robot.log[3:]] == [(None, None), ("off", body)]
    assert suction.held_offset() is None and not suction.check_grasp()
    suction.release()
    assert len(robot.log) == 5
    world.close()


def test_a_cup_touching_nothing_or_no_block_grips_nothing():
    with World() as world:
        robot = UR5e(world)
        suction = Suction(world, robot)
        assert suction.touching() is None
        assert suction.activate() is None
        assert suction.activate(robot.body) is None  # the arm itself is no block
        assert suction.held is None and robot.log == []


def test_the_load_is_split_along_any_axis_of_the_cup():
    # an axis off every coordinate axis: f . a = -0.24, a pull of 0.24 N
    load = GripLoad.of(
        np.array([1.0, 2.0, 3.0]), np.array([0.03, 0.04, 0.12]), np.array([0.48, 0.6, -0.64]), 15.0
    )
    assert load.pull == pytest.approx(0.24)
    assert load.shear == pytest.approx(np.linalg.norm([1.1152, 2.144, 2.8464]))
    assert load.moment == pytest.approx(0.13)
    assert load.share == pytest.approx(0.984)


def test_the_window_averages_each_moment_component_on_its_own():
    window = LoadWindow(2)
    zero = np.zeros(3)
    assert window.add(zero, np.array([0.1, 0.2, 0.3])) is None
    _, moment = window.add(zero, np.array([0.3, 0.4, 0.5]))
    assert moment == pytest.approx((0.2, 0.3, 0.4))


def test_a_block_resting_on_the_table_while_gripped_is_not_judged():
    world, _, suction, body, held = _touch_and_grip(SUCTION)
    world.step(100)
    world.close()
    assert held == body
    assert (suction.peak_pull_n, suction.peak_shear_n, suction.peak_moment_nm) == (0.0, 0.0, 0.0)


def test_the_cup_fits_a_face_with_its_radius_to_the_edge_less_a_tenth_of_a_millimetre():
    # 4.5 mm off the centre of a 25 mm face leaves 8.0 mm, the cup's radius
    cube = (0.025, 0.025, 0.025)
    world, _, suction, body, held = _touch_and_grip(SUCTION, (0.0, 0.0045), cube)
    world.close()
    assert held == body
    world, _, suction, _, held = _touch_and_grip(SUCTION, (0.0, 0.0046), cube)
    world.close()
    assert held is None
    assert suction.refused == "the cup sits 4.6 mm off the face centre, 0.1 mm over the face's edge"


def test_a_cup_in_a_second_simulation_carries_and_releases_there_and_touches_again():
    first = World()  # the cup's world is not PyBullet's first client
    try:
        world, robot, suction, body, held = _touch_and_grip(SUCTION)
        assert world.cid != first.cid and held == body
        lifted = robot.tip_pose()
        lifted[2, 3] += 0.05
        assert robot.move_line(lifted).status.ok
        assert suction.check_grasp() and suction.peak_pull_n > 0.3  # judged while carried
        lifted[2, 3] -= 0.05
        assert robot.move_line(lifted).status.ok
        suction.release()
        assert pybullet.getNumConstraints(physicsClientId=world.cid) == 0
        # the cup and the block collide again: pressing down stops on the block
        lower = robot.tip_pose()
        lower[2, 3] -= 0.01
        outcome = robot.move_line(lower, speed=0.05, stop=lambda: suction.touching() is not None)
        assert outcome.status == "stopped" and suction.touching() == body
        world.close()
    finally:
        first.close()


def test_a_carried_block_is_judged_while_other_blocks_rest_on_the_table():
    world, robot, suction, body, held = _touch_and_grip(SuctionParams(rated_force_n=0.33))
    world.add_block(BlockSpec(Shape.CUBOID, (0.025,) * 3), (0.2, -0.5, 0.0125), yaw_matrix(0.0))
    world.settle(max_seconds=0.1)
    lifted = robot.tip_pose()
    lifted[2, 3] += 0.15
    robot.move_line(lifted)
    world.close()
    assert held == body and suction.held is None and "pull" in suction.dropped


def test_a_slow_lift_loads_the_cup_with_the_weight_and_its_moment_about_the_cup():
    # the 0.31 N slab gripped 15 mm from its centre: 0.0046 N m; gripped at its centre: none
    world, robot, suction, body, held = _touch_and_grip(SUCTION, (0.015, 0.0))
    lifted = robot.tip_pose()
    lifted[2, 3] += 0.05
    assert robot.move_line(lifted, speed=0.05).status.ok
    world.close()
    assert held == body and suction.dropped is None
    assert 0.30 < suction.peak_pull_n < 0.35 and suction.peak_shear_n < 0.01
    assert 0.0045 < suction.peak_moment_nm < 0.0052
    world, robot, suction, body, held = _touch_and_grip(SUCTION)
    lifted = robot.tip_pose()
    lifted[2, 3] += 0.05
    assert robot.move_line(lifted, speed=0.05).status.ok
    world.close()
    assert 0.30 < suction.peak_pull_n < 0.35 and suction.peak_moment_nm < 0.0002
