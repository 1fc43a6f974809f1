"""The settle loop's counting, step by step: one body on a scripted track (where it is after
each number of steps), in a world of binary-exact times (1/64 s steps), so every outcome's
seconds are exact."""

import math
from dataclasses import replace

import pytest

from idfra.config import FALL_REST_CHECKS, PHYSICS
from idfra.sim.settle import SettleOutcome, drift_within, settle, turn_angle

STILL = (0.0, 0.0, 0.0, 1.0)
# 1/64 s steps, a rest check every 4 of them, a drift window of 4 checks (5 poses)
TIMES = replace(
    PHYSICS,
    dt=1.0 / 64.0,
    rest_check_seconds=4.0 / 64.0,
    rest_drift_window_seconds=16.0 / 64.0,
    rest_min_seconds=8.0 / 64.0,
    settle_seconds=1.0,
)
# a check every step and a window of one check (both rounded up from a quarter of a step),
# the least time a quarter of a step too
EVERY_STEP = replace(
    TIMES,
    rest_check_seconds=1.0 / 256.0,
    rest_drift_window_seconds=1.0 / 256.0,
    rest_min_seconds=1.0 / 256.0,
)


class _Track:
    """A client whose one body is at ``x_m(steps)`` on the x axis after ``steps`` steps."""

    def __init__(self, x_m):
        self.x_m = x_m
        self.steps = 0
        self.calls: list[int] = []

    def step(self, n: int) -> None:
        self.calls.append(n)
        self.steps += n

    def getBasePositionAndOrientation(self, body: int):
        assert body == 7
        return (self.x_m(self.steps), 0.0, 0.0), STILL


def _settle(x_m, params=TIMES, **kwargs):
    track = _Track(x_m)
    outcome = settle(track, [7], params, track.step, **kwargs)  # type: ignore[arg-type]
    assert sum(track.calls) == track.steps
    return outcome, track


def _still(steps: int) -> float:
    return 0.0


def _moving(steps: int) -> float:
    return 0.001 * steps  # 1 mm a step: never at rest


def test_a_still_body_rests_once_the_window_is_full_and_the_least_time_has_passed():
    # the window is full at the 5th check (20 steps), past the least time (8 steps)
    outcome, track = _settle(_still)
    assert outcome == SettleOutcome(20 / 64, True, False)
    assert track.calls == [4] * 5
    # the least time later than the full window: the check at 32 steps, not one after
    outcome, _ = _settle(_still, replace(TIMES, rest_min_seconds=0.5))
    assert outcome == SettleOutcome(32 / 64, True, False)


def test_a_check_and_a_window_shorter_than_a_step_are_one_step_and_one_check():
    outcome, track = _settle(_still, EVERY_STEP)
    assert outcome == SettleOutcome(2 / 64, True, False)
    assert track.calls == [1, 1]
    # a budget under a step is one step; the window is not full then
    outcome, track = _settle(_still, replace(EVERY_STEP, settle_seconds=1.0 / 256.0))
    assert outcome == SettleOutcome(1 / 64, False, False)
    assert track.calls == [1]


def test_the_last_check_comes_at_the_end_of_the_budget():
    outcome, track = _settle(_moving, max_seconds=10 / 64)
    assert outcome == SettleOutcome(10 / 64, False, False)
    assert track.calls == [4, 4, 2]


def test_stop_ends_settling_at_the_check_it_is_asked():
    asked: list[int] = []

    def stop() -> bool:
        asked.append(track.steps)
        return len(asked) == 3

    track = _Track(_moving)
    outcome = settle(track, [7], TIMES, track.step, stop=stop)  # type: ignore[arg-type]
    assert outcome == SettleOutcome(12 / 64, False, True)
    assert asked == [4, 8, 12]


def test_a_window_that_drifts_by_its_bound_against_its_last_pose_is_not_at_rest():
    # 0.015 mm a check: 0.06 mm over the window (past the 0.05 mm bound), though no pose
    # lies more than 0.045 mm from the one before the last
    outcome, _ = _settle(lambda steps: 0.015e-3 * steps / 4)
    assert outcome == SettleOutcome(1.0, False, False)


def test_a_fall_rests_after_its_rest_checks_in_a_row():
    assert FALL_REST_CHECKS == 2
    slow = replace(TIMES, rest_min_seconds=1.0, settle_seconds=2.0)  # the window: at 64 steps
    # quiet from the first check: the 2nd and 3rd checks each saw no motion
    outcome, _ = _settle(_still, slow, fallen=lambda poses: True)
    assert outcome == SettleOutcome(12 / 64, True, False)
    # never fallen: the long window alone
    outcome, _ = _settle(_still, slow, fallen=lambda poses: False)
    assert outcome == SettleOutcome(1.0, True, False)


def test_a_fall_rests_once_its_last_pose_has_left_its_place():
    # creeping 0.4 µm a check (quiet for the fall's rest rule of 1 µm), past 2.2 µm (the
    # "fallen" line) at the 6th check
    slow = replace(TIMES, rest_min_seconds=1.0, settle_seconds=2.0)
    outcome, _ = _settle(
        lambda steps: 1e-7 * steps,
        slow,
        fallen=lambda poses: poses[0][0][0] > 2.2e-6,
        fall_rest_mm=1e-3,
    )
    assert outcome == SettleOutcome(24 / 64, True, False)
    # moving 0.5 µm a check, more than the rule's 0.4 µm: the long window ends it
    outcome, _ = _settle(
        lambda steps: 1.25e-7 * steps, slow, fallen=lambda poses: True, fall_rest_mm=4e-4
    )
    assert outcome == SettleOutcome(1.0, True, False)


def test_drift_is_compared_with_its_bounds_inclusively():
    origin = [((0.0, 0.0, 0.0), STILL)]
    assert drift_within(origin, origin, 0.0, 0.0) is True
    one_mm = [((0.001, 0.0, 0.0), STILL)]
    assert drift_within(origin, one_mm, 1.0, 0.0) is True
    assert drift_within(origin, one_mm, 0.999, 1.0) is False
    with pytest.raises(ValueError):
        drift_within(origin, origin * 2, 1.0, 1.0)


def test_a_quarter_turn_is_half_pi():
    quarter = (0.0, 0.0, math.sin(math.pi / 4), math.cos(math.pi / 4))
    assert turn_angle(STILL, quarter) == pytest.approx(math.pi / 2, abs=1e-12)
    assert turn_angle(quarter, STILL) == pytest.approx(math.pi / 2, abs=1e-12)
    with pytest.raises(ValueError):
        turn_angle(STILL, (0.0, 0.0, 1.0))
