"""One settle routine for every world: step until nothing has moved for a long window.

At rest means *drift*, not speed: at every sample of the last ``rest_drift_window_seconds``
each body was within ``rest_drift_mm`` and ``rest_drift_rad`` of where it is now. A speed
threshold can be fooled by a topple that starts slowly (a tower creeping at a few mm/s
before it falls) and comparing only the window's ends by a block that rocks; a block at
rest in PyBullet is still to well below these bounds, so anything moving keeps the world
stepping until the motion stops or grows into a fall.
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Callable, Sequence
from dataclasses import dataclass

from idfra.bullet import BulletClient
from idfra.config import (
    FALL_REST_CHECKS,
    FALL_REST_DRIFT_MM,
    FALL_REST_DRIFT_RAD,
    PhysicsParams,
)

Pose = tuple[tuple[float, float, float], tuple[float, float, float, float]]


@dataclass(frozen=True)
class SettleOutcome:
    seconds: float  # simulated time spent
    at_rest: bool  # False when the time ran out or ``stop`` asked to end first
    stopped: bool  # ``stop`` returned True


def turn_angle(a: Sequence[float], b: Sequence[float]) -> float:
    """Angle (rad) between two unit quaternions (xyzw)."""
    dot = abs(sum(x * y for x, y in zip(a, b, strict=True)))
    return 2.0 * math.acos(min(1.0, dot))


def drift_within(
    before: Sequence[Pose], after: Sequence[Pose], drift_mm: float, drift_rad: float
) -> bool:
    """Did every body move at most ``drift_mm`` and turn at most ``drift_rad``?"""
    for (p0, q0), (p1, q1) in zip(before, after, strict=True):
        if 1000.0 * math.dist(p0, p1) > drift_mm or turn_angle(q0, q1) > drift_rad:
            return False
    return True


def settle(
    client: BulletClient,
    bodies: Sequence[int],
    params: PhysicsParams,
    step: Callable[[int], None],
    *,
    max_seconds: float | None = None,
    stop: Callable[[], bool] | None = None,
    fallen: Callable[[list[Pose]], bool] | None = None,
    fall_rest_mm: float = FALL_REST_DRIFT_MM,
    fall_rest_rad: float = FALL_REST_DRIFT_RAD,
) -> SettleOutcome:
    """Step (``step(n)`` advances n physics steps) until the bodies rest or time runs out.

    Args:
        max_seconds: the budget; ``params.settle_seconds`` when None.
        stop: checked after every rest check; True ends settling (say, a block already fell).
        fallen: given the bodies' poses, whether a block has left its place. Where it has,
            the bodies are at rest as soon as none moved more than ``fall_rest_mm`` or
            turned more than ``fall_rest_rad`` over each of the last ``FALL_REST_CHECKS``
            rest checks: the long window guards a verdict, and this one is known (the
            motion of a fall that has ended dies away geometrically).
        fall_rest_mm, fall_rest_rad: that rule's drift bounds per rest check.
    """
    p = params
    budget = p.settle_seconds if max_seconds is None else max_seconds
    max_steps = max(1, round(budget / p.dt))
    min_steps = min(max_steps, round(p.rest_min_seconds / p.dt))
    every = max(1, round(p.rest_check_seconds / p.dt))
    window = max(1, round(p.rest_drift_window_seconds / (every * p.dt)))
    history: deque[list[Pose]] = deque(maxlen=window + 1)
    bodies = list(bodies)
    steps = 0
    still = 0  # rest checks in a row over which no body moved beyond the fall's rest drift
    while steps < max_steps:
        n = min(every, max_steps - steps)
        step(n)
        steps += n
        if stop is not None and stop():
            return SettleOutcome(steps * p.dt, False, True)
        history.append([client.getBasePositionAndOrientation(b) for b in bodies])
        if fallen is not None and len(history) >= 2:
            quiet = drift_within(history[-2], history[-1], fall_rest_mm, fall_rest_rad)
            still = still + 1 if quiet else 0
            if still >= FALL_REST_CHECKS and fallen(history[-1]):
                return SettleOutcome(steps * p.dt, True, False)
        if (
            steps >= min_steps
            and len(history) == history.maxlen
            and all(
                drift_within(past, history[-1], p.rest_drift_mm, p.rest_drift_rad)
                for past in history
            )
        ):
            return SettleOutcome(steps * p.dt, True, False)
    return SettleOutcome(steps * p.dt, False, False)
