"""Collision-aware motion: a transit that would hit a placed tall block goes over it; a way
down through a block is refused before the arm moves."""

from __future__ import annotations

from collections.abc import Iterator

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.bullet import pybullet
from idfra.config import PATH_CLEARANCE_M
from idfra.sim import kinematics
from idfra.sim.clearpath import Hit, PathCheck
from idfra.sim.primitives import Arm
from idfra.sim.robot import HOME_TIP, UR5e
from idfra.sim.suction import Suction
from idfra.sim.world import BlockSpec, World, pose_matrix

CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))
TOWER = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.2))
LINTEL = BlockSpec(Shape.CUBOID, (0.1, 0.025, 0.025))


@pytest.fixture
def arm() -> Iterator[Arm]:
    with World() as world:
        robot = UR5e(world)
        made = Arm(world, robot, Suction(world, robot))
        made.paths = PathCheck(world, robot)
        yield made


def _held_cube(arm: Arm) -> tuple[int, np.ndarray]:
    body = arm.world.add_block(CUBE, (0.12, -0.55, 0.0125), np.eye(3))
    arm.world.settle(max_seconds=0.3)
    assert arm.pick(0, body)
    grip = arm.believed_grip()
    assert grip is not None
    return body, grip


def _target_beyond(arm: Arm, body: int, x: float) -> np.ndarray:
    now = arm.world.pose(body)
    return pose_matrix((x, now[1, 3], now[2, 3]), now[:3, :3])


def test_a_straight_transit_through_a_tall_block_is_raised_over_it(arm):
    body, grip = _held_cube(arm)
    tower = arm.world.add_block(TOWER, (0.0, -0.55, 0.1), np.eye(3))  # stands in the way
    before = arm.world.pose(tower)
    target = _target_beyond(arm, body, -0.12)
    straight = arm._legs_hit([target], grip, body, arm.obstacles(body), PATH_CLEARANCE_M)
    assert isinstance(straight, Hit)  # the straight line of today's transit hits the tower
    assert straight.what == "the arm" and straight.obstacle == tower  # the tool rod, first
    outcome = arm.transit(target, 0, "carry", attached=grip, held=body)
    assert outcome is not None and outcome.status.ok
    assert arm.detours == 1 and arm.events == []
    assert arm.suction.held == body
    assert np.linalg.norm(arm.world.pose(tower)[:3, 3] - before[:3, 3]) < 1e-4
    reached = arm.world.pose(body)[:3, 3]
    assert np.linalg.norm(reached - target[:3, 3]) < 0.003


def test_a_clear_straight_transit_stays_straight(arm):
    body, grip = _held_cube(arm)
    target = _target_beyond(arm, body, -0.12)
    outcome = arm.transit(target, 0, "carry", attached=grip, held=body)
    assert outcome is not None and outcome.status.ok
    assert arm.detours == 0 and arm.events == []


def test_no_clear_path_when_the_target_is_inside_a_block(arm):
    body, grip = _held_cube(arm)
    target = _target_beyond(arm, body, -0.12)
    wall = arm.world.add_block(TOWER, (-0.12, -0.55, 0.1), np.eye(3))  # around the target
    tip = arm.robot.tip_pose()
    assert arm.transit(target, 4, "carry", attached=grip, held=body) is None
    assert [(e.type, e.block) for e in arm.events] == [("no_clear_path", 4)]
    # the first candidate's (the straight line's) first hit is the one reported
    assert arm.events[0].detail.startswith("carry: the arm would come 2.1 mm from body ")
    assert f"from body {wall} (tip at -0.092, -0.550, 0.120 m)" in arm.events[0].detail
    assert np.linalg.norm(arm.robot.tip_pose()[:3, 3] - tip[:3, 3]) < 1e-4  # never moved
    assert arm.detours == 0


def test_a_way_down_through_a_block_is_refused_and_one_beside_a_neighbour_is_not(arm):
    body, grip = _held_cube(arm)
    goal = pose_matrix((0.0, -0.5, 0.0125 + arm.motion.release_gap_m), np.eye(3))
    hover = goal.copy()
    hover[2, 3] += 0.04
    neighbour = arm.world.add_block(CUBE, (0.025, -0.5, 0.0125), np.eye(3))  # flush beside
    assert arm.column_clear([hover, goal], 0, "lower", grip, body)
    lintel = arm.world.add_block(LINTEL, (0.0, -0.5, 0.04), np.eye(3))  # over the target
    assert not arm.column_clear([hover, goal], 0, "lower", grip, body)
    assert [e.type for e in arm.events] == ["no_clear_path"]
    assert f"from body {lintel}" in arm.events[0].detail
    assert arm.events[0].detail.startswith("lower: the held block would come ")
    assert neighbour != lintel


def _tip_line(
    robot: UR5e, start: tuple[float, float, float], end: tuple[float, float, float], n: int
):
    """Joints for ``n`` cup-down tip poses evenly along a straight line (world = base frame)."""
    poses = np.repeat(HOME_TIP[None], n, axis=0)
    poses[:, :3, 3] = np.linspace(start, end, n)
    found = kinematics.solve_tip_path(poses, robot.home)
    assert found.all_ok
    return found.joints


@pytest.fixture
def second_world() -> Iterator[PathCheck]:
    """A path check in a world that is not PyBullet's first client (another is open)."""
    with World() as first, World() as world:
        assert world.cid != first.cid
        first.add_block(TOWER, (0.3, -0.3, 0.1), np.eye(3))  # what a check of the wrong world meets
        yield PathCheck(world, UR5e(world))


def test_the_path_check_reads_its_own_world_and_counts_its_queries(second_world):
    check = second_world
    world = check.world
    tower = world.add_block(TOWER, (0.0, -0.4, 0.1), np.eye(3))
    clear = world.add_block(CUBE, (0.2, -0.2, 0.0125), np.eye(3))
    # 0.1 m of tip travel in 21 waypoints, checked every 0.01 m: waypoints 0, 2, ..., 20
    through = _tip_line(check.robot, (-0.05, -0.4, 0.1), (0.05, -0.4, 0.1), 21)
    assert check.queries == 0
    hit = check.first_hit(through, [clear, tower], min_distance_m=0.0)
    assert hit is not None and hit.what == "the arm" and hit.obstacle == tower
    over = _tip_line(check.robot, (-0.05, -0.4, 0.3), (0.05, -0.4, 0.3), 21)
    before = check.queries
    assert check.first_hit(over, [clear, tower], min_distance_m=0.005) is None
    assert check.queries - before == 11 * 2  # each checked waypoint against each obstacle


def test_an_empty_path_hits_nothing_and_a_single_waypoint_is_checked(second_world):
    check = second_world
    wall = check.world.add_block(TOWER, (0.0, -0.4, 0.1), np.eye(3))
    assert check.first_hit(np.zeros((0, 6)), [wall], min_distance_m=0.0) is None
    inside = _tip_line(check.robot, (0.0, -0.4, 0.15), (0.0, -0.4, 0.15), 1)
    assert check.first_hit(inside, [], min_distance_m=0.0) is None  # nothing to meet
    hit = check.first_hit(inside, [wall], min_distance_m=0.0)
    assert hit is not None and hit.distance_m < 0 and hit.at == pytest.approx((0.0, -0.4, 0.15))


def test_a_waypoint_just_inside_the_clearance_is_a_hit_and_just_outside_is_not(second_world):
    check = second_world
    world, robot = check.world, check.robot
    wall = world.add_block(TOWER, (0.0, -0.4, 0.1), np.eye(3))
    above = _tip_line(robot, (0.0, -0.4, 0.25), (0.0, -0.4, 0.25), 1)
    robot.reset(above[0])
    distance = min(
        p[8] for p in pybullet.getClosestPoints(robot.body, wall, 0.2, physicsClientId=world.cid)
    )
    assert 0.0 < distance < 0.1
    hit = check.first_hit(above, [wall], min_distance_m=distance + 5e-5)
    assert hit is not None and hit.distance_m == pytest.approx(distance, abs=1e-9)
    assert check.first_hit(above, [wall], min_distance_m=distance - 5e-5) is None


def test_the_check_puts_the_arm_and_the_held_block_back_with_their_velocities(second_world):
    check = second_world
    world, robot = check.world, check.robot
    cid = world.cid
    held = world.add_block(CUBE, (0.2, -0.3, 0.2), np.eye(3))
    wall = world.add_block(TOWER, (0.0, -0.4, 0.1), np.eye(3))
    for k, j in enumerate(robot.joints):
        pybullet.resetJointState(
            robot.body, j, float(robot.home[k]), 0.1 * (k + 1), physicsClientId=cid
        )
    pybullet.resetBaseVelocity(held, [0.1, -0.2, 0.3], [1.0, 2.0, -3.0], physicsClientId=cid)
    joints_before = pybullet.getJointStates(robot.body, robot.joints, physicsClientId=cid)
    pose_before = pybullet.getBasePositionAndOrientation(held, physicsClientId=cid)
    grip = np.eye(4)
    grip[2, 3] = 0.05
    path = _tip_line(robot, (-0.05, -0.4, 0.3), (0.05, -0.4, 0.3), 11)
    check.first_hit(path, [wall], min_distance_m=0.005, held=held, grip=grip)
    after = pybullet.getJointStates(robot.body, robot.joints, physicsClientId=cid)
    assert [s[:2] for s in after] == [s[:2] for s in joints_before]
    assert pybullet.getBasePositionAndOrientation(held, physicsClientId=cid) == pose_before
    linear, angular = pybullet.getBaseVelocity(held, physicsClientId=cid)
    assert linear == pytest.approx((0.1, -0.2, 0.3)) and angular == pytest.approx((1.0, 2.0, -3.0))


def test_waypoints_are_sampled_every_step_of_tip_travel_with_the_last():
    from idfra.sim.clearpath import _samples

    line = np.column_stack([np.arange(8) * 0.005, np.zeros(8), np.zeros(8)])  # 0.035 m
    assert _samples(line, 0.01) == [0, 2, 4, 6, 7]
    short = line[:3] * 0.4  # 0.004 m, under one step: its ends only
    assert _samples(short, 0.01) == [0, 2]
    still = np.zeros((3, 3))
    assert _samples(still, 0.01) == [0, 2]
    uneven = np.array([[0.0, 0.0, 0.0], [0.02, 0.0, 0.0], [0.03, 0.0, 0.0]])
    assert _samples(uneven, 0.01) == [0, 1, 2]  # a first step longer than the sampling one


def test_the_held_block_is_carried_along_the_path_and_named_when_it_hits(second_world):
    # the tip passes 4 cm over a 0.2 m tower; the cube held 5 cm under it does not clear it
    check = second_world
    world, robot = check.world, check.robot
    held = world.add_block(CUBE, (0.2, -0.3, 0.0125), np.eye(3))
    tower = world.add_block(TOWER, (0.0, -0.4, 0.1), np.eye(3))
    path = _tip_line(robot, (-0.08, -0.4, 0.24), (0.08, -0.4, 0.24), 17)
    assert check.first_hit(path, [tower], min_distance_m=0.005) is None  # the arm alone
    grip = np.eye(4)
    grip[2, 3] = 0.05  # along the tip's z, which points down
    hit = check.first_hit(path, [tower], min_distance_m=0.005, held=held, grip=grip)
    assert hit is not None and hit.what == "the held block" and hit.obstacle == tower
    assert hit.at[0] < 0.0  # on the way in, before the tip is over the tower
