"""Time-parameterisation: when to be at each waypoint of a joint path, within the arm's limits.

A path is a sequence of joint configurations, dense enough that the straight joint-space
segments between them follow the intended motion. It is timed by the classic two-pass
scheme of time-optimal path parameterisation, on the waypoint index ``s``: at each waypoint
the squared path speed ``x = ṡ²`` is capped so every joint and the tool stay within their
speeds, and so the path's bend there (``q''``) uses at most half of each joint's
acceleration; then a forward pass (accelerating from rest) and a backward pass (braking to
rest) limit how fast ``x`` may change, ``|q' s̈ + q'' x| <= a`` per joint. A segment's
duration follows from the speeds at its ends. A final uniform stretch makes sure of the
limits where the discretisation left a hair over them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from idfra.config import MOTION_LIMITS, MotionLimits

LIMIT_SLACK = 1e-9  # relative slack when comparing against a limit


@dataclass(frozen=True)
class TimedPath:
    """A joint path with its timing and the peaks it reaches."""

    joints: np.ndarray  # (N, 6)
    times_s: np.ndarray  # (N,) from 0, increasing

    @property
    def duration_s(self) -> float:
        return float(self.times_s[-1]) if len(self.times_s) else 0.0

    def joint_velocities(self) -> np.ndarray:
        """(N-1, 6): the constant velocity of each segment."""
        return np.diff(self.joints, axis=0) / np.diff(self.times_s)[:, None]

    def joint_accelerations(self) -> np.ndarray:
        """(N, 6): velocity change at each waypoint over the time around it (rest at ends)."""
        return _node_accelerations(np.diff(self.joints, axis=0), np.diff(self.times_s))

    def peak_joint_speeds(self) -> np.ndarray:
        if len(self.joints) < 2:
            return np.zeros(self.joints.shape[1] if self.joints.ndim == 2 else 6)
        peaks: np.ndarray = np.abs(self.joint_velocities()).max(axis=0)
        return peaks


def _node_accelerations(steps: np.ndarray, durations: np.ndarray) -> np.ndarray:
    """Acceleration at every node: (v_after - v_before) / mean of the two durations."""
    velocity = steps / durations[:, None]
    zero = np.zeros((1, steps.shape[1]))
    before = np.vstack([zero, velocity])
    after = np.vstack([velocity, zero])
    span_before = np.concatenate([[0.0], durations])
    span_after = np.concatenate([durations, [0.0]])
    accelerations: np.ndarray = (after - before) / ((span_before + span_after) / 2.0)[:, None]
    return accelerations


UNBOUNDED_SPEED2 = 1e12  # x where nothing caps it (no joint moves)
CURVATURE_SHARE = 0.5  # share of a joint's acceleration the path's bend may take


def _tangential_room(
    tangent: list[float], bend: list[float], x: float, accel: list[float]
) -> float:
    """Largest |s̈| along a segment of joint direction ``tangent`` at squared speed ``x``
    (plain floats: the passes call it once per waypoint, on six joints)."""
    least = math.inf
    for t, b, a in zip(tangent, bend, accel, strict=True):
        if abs(t) > 1e-15:
            least = min(least, (a - abs(b) * x) / abs(t))
    return least if least == math.inf else max(0.0, least)


def time_parameterise(
    joints: np.ndarray,
    tips_m: np.ndarray | None = None,
    limits: MotionLimits = MOTION_LIMITS,
    *,
    min_segment_s: float | None = None,
) -> TimedPath:
    """Times for a joint path that respect ``limits``, starting and ending at rest.

    Args:
        joints: (N, 6) waypoints; repeated waypoints are kept, and take ``min_segment_s``.
        tips_m: (N, 3) tool positions at the waypoints, for the tool speed limit.
        min_segment_s: no segment faster than this (the pace the path was planned at).
    """
    joints = np.asarray(joints, dtype=float)
    if joints.ndim != 2 or len(joints) == 0:
        raise ValueError(f"a joint path must have shape (N, joints), got {joints.shape}")
    if len(joints) == 1:
        return TimedPath(joints, np.zeros(1))
    speed = np.asarray(limits.joint_speed_rad_s, dtype=float)
    accel = np.asarray(limits.joint_accel_rad_s2, dtype=float)
    steps = np.diff(joints, axis=0)  # q' per segment (ds = 1)
    n = len(joints)
    bends = np.zeros_like(joints)
    bends[1:-1] = steps[1:] - steps[:-1]  # q'' at the inner waypoints
    # caps on x = ṡ² at every waypoint, from both segments around it
    pace = limits.min_segment_s if min_segment_s is None else max(min_segment_s, 1e-9)
    seg_cap = np.min(
        np.where(np.abs(steps) > 1e-15, (speed / np.maximum(np.abs(steps), 1e-15)) ** 2, np.inf),
        axis=1,
    )
    if tips_m is not None:
        travel = np.linalg.norm(np.diff(np.asarray(tips_m, dtype=float), axis=0), axis=1)
        seg_cap = np.minimum(
            seg_cap,
            np.where(travel > 0, (limits.tcp_speed_m_s / np.maximum(travel, 1e-15)) ** 2, np.inf),
        )
    seg_cap = np.minimum(seg_cap, 1.0 / pace**2)
    cap = np.full(n, np.inf)
    cap[:-1] = seg_cap
    cap[1:] = np.minimum(cap[1:], seg_cap)
    bend_cap = np.min(
        np.where(
            np.abs(bends) > 1e-15,
            CURVATURE_SHARE * accel / np.maximum(np.abs(bends), 1e-15),
            np.inf,
        ),
        axis=1,
    )
    cap = np.minimum(cap, bend_cap)
    cap[0] = cap[-1] = 0.0  # at rest at both ends
    # a path that does not move has no speed cap
    xs = [float(v) for v in np.minimum(cap, UNBOUNDED_SPEED2)]
    step_rows, bend_rows, accel_row = steps.tolist(), bends.tolist(), accel.tolist()
    for k in range(n - 1):  # accelerate
        room = _tangential_room(step_rows[k], bend_rows[k], xs[k], accel_row)
        xs[k + 1] = min(xs[k + 1], xs[k] + 2.0 * min(room, UNBOUNDED_SPEED2))
    for k in range(n - 2, -1, -1):  # brake
        room = _tangential_room(step_rows[k], bend_rows[k + 1], xs[k + 1], accel_row)
        xs[k] = min(xs[k], xs[k + 1] + 2.0 * min(room, UNBOUNDED_SPEED2))
    x = np.array(xs)
    root = np.sqrt(np.maximum(x, 0.0))
    speed_sum = root[:-1] + root[1:]
    durations = np.where(speed_sum > 0, 2.0 / np.maximum(speed_sum, 1e-300), limits.min_segment_s)
    durations = np.maximum(durations, limits.min_segment_s)
    # rounding can leave a hair over a limit: stretch uniformly to be sure
    ratio = float((np.abs(_node_accelerations(steps, durations)) / accel).max())
    if ratio > 1.0:
        durations *= np.sqrt(ratio) * (1.0 + LIMIT_SLACK)
    return TimedPath(joints, np.concatenate([[0.0], np.cumsum(durations)]))
