import numpy as np
import pytest

from idfra.config import MOTION_LIMITS, MotionLimits
from idfra.sim.kinematics import forward_tip
from idfra.sim.timing import time_parameterise


def _within_limits(timed, limits=MOTION_LIMITS) -> None:
    assert np.all(np.diff(timed.times_s) > 0)
    assert np.all(timed.peak_joint_speeds() <= np.asarray(limits.joint_speed_rad_s) + 1e-9)
    accel = np.abs(timed.joint_accelerations()).max(axis=0)
    assert np.all(accel <= np.asarray(limits.joint_accel_rad_s2) * (1 + 1e-6))


def test_single_joint_move_takes_the_trapezoid_time():
    # 3 rad on the base joint: accelerate to 3.14 rad/s at 5 rad/s², cruise, brake
    joints = np.zeros((601, 6))
    joints[:, 0] = np.linspace(0.0, 3.0, 601)
    timed = time_parameterise(joints)
    v, a = MOTION_LIMITS.joint_speed_rad_s[0], MOTION_LIMITS.joint_accel_rad_s2[0]
    trapezoid = 3.0 / v + v / a
    _within_limits(timed)
    assert timed.duration_s == pytest.approx(trapezoid, rel=0.03)
    assert timed.peak_joint_speeds()[0] == pytest.approx(v, rel=0.01)


def test_short_move_never_reaches_full_speed():
    joints = np.zeros((201, 6))
    joints[:, 2] = np.linspace(0.0, 0.2, 201)
    timed = time_parameterise(joints)
    a = MOTION_LIMITS.joint_accel_rad_s2[2]
    _within_limits(timed)
    assert timed.duration_s == pytest.approx(2.0 * np.sqrt(0.2 / a), rel=0.03)


def test_reversing_path_stops_at_the_turn():
    there = np.linspace(0.0, 1.0, 101)
    joints = np.zeros((201, 6))
    joints[:, 3] = np.concatenate([there, there[::-1][1:]])
    timed = time_parameterise(joints)
    _within_limits(timed)
    velocity = timed.joint_velocities()[:, 3]
    assert abs(velocity[99]) < 0.2 and abs(velocity[100]) < 0.2


def test_random_smooth_paths_stay_within_joint_and_tool_limits():
    rng = np.random.default_rng(3)
    limits = MotionLimits(tcp_speed_m_s=0.25)
    for _ in range(5):
        start, end = rng.uniform(-2, 2, (2, 6))
        s = np.linspace(0.0, 1.0, 300)[:, None]
        joints = start + (end - start) * (10 * s**3 - 15 * s**4 + 6 * s**5)
        tips = forward_tip(joints)[:, :3, 3]
        timed = time_parameterise(joints, tips, limits)
        _within_limits(timed, limits)
        tool_speed = np.linalg.norm(np.diff(tips, axis=0), axis=1) / np.diff(timed.times_s)
        assert tool_speed.max() <= limits.tcp_speed_m_s + 1e-9


def test_path_of_one_waypoint_takes_no_time():
    assert time_parameterise(np.zeros((1, 6))).duration_s == 0.0


def test_path_must_be_two_dimensional():
    with pytest.raises(ValueError, match="shape"):
        time_parameterise(np.zeros(6))


def test_path_is_never_faster_than_its_planned_pace():
    joints = np.zeros((101, 6))
    joints[:, 0] = np.linspace(0.0, 0.01, 101)  # slow enough for every limit
    timed = time_parameterise(joints, min_segment_s=0.01)
    assert np.all(np.diff(timed.times_s) >= 0.01 - 1e-12)
