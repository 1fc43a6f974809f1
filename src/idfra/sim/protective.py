"""The protective stop: a UR5e stops when it meets a force above its safety limit.

A real UR5e's safety system stops the arm when the force it exerts exceeds the configured
limit (``PROTECTIVE_STOP_FORCE_N``, the factory default). Here, every
``PROTECTIVE_STOP_CHECK_STEPS`` physics steps, the contact forces on the arm's links and on
the block the cup holds, from everything else, are summed (normal and friction, as vectors)
and averaged over ``PROTECTIVE_STOP_WINDOW_S``; above the limit the stop trips. Once tripped
it stays tripped: the arm holds where it is and every later motion is refused
(``UR5e.follow``).
"""

from __future__ import annotations

from collections import deque
from collections.abc import Callable

import numpy as np

from idfra.bullet import pybullet
from idfra.config import (
    PROTECTIVE_STOP_CHECK_STEPS,
    PROTECTIVE_STOP_FORCE_N,
    PROTECTIVE_STOP_WINDOW_S,
)
from idfra.sim.world import World


class ProtectiveStop:
    """Watches one arm (``robot`` body) and the block it holds (``held()``)."""

    def __init__(
        self,
        world: World,
        robot: int,
        held: Callable[[], int | None],
        *,
        force_limit_n: float = PROTECTIVE_STOP_FORCE_N,
    ) -> None:
        self.world = world
        self.robot = robot
        self.held = held
        self.force_limit_n = force_limit_n
        self.tripped: str | None = None  # why the arm stopped, once it has
        self.peak_force_n = 0.0  # of the averaged force
        period = PROTECTIVE_STOP_CHECK_STEPS * world.params.dt
        window = max(1, round(PROTECTIVE_STOP_WINDOW_S / period))
        self._forces: deque[np.ndarray] = deque(maxlen=window)
        world.add_step_hook(PROTECTIVE_STOP_CHECK_STEPS, self._check)

    def contact_force(self) -> np.ndarray:
        """The summed contact force on the arm and the held block from everything else (N)."""
        cid = self.world.cid
        held = self.held()
        total = np.zeros(3)
        for body in (self.robot, held):
            if body is None:
                continue
            for point in pybullet.getContactPoints(bodyA=body, physicsClientId=cid):
                other = point[2]
                if other in (self.robot, held):
                    continue  # the cup on the block it holds
                total += point[9] * np.asarray(point[7])
                total += point[10] * np.asarray(point[11]) + point[12] * np.asarray(point[13])
        return total

    def _check(self, _steps: int) -> None:
        if self.tripped is not None:
            return
        self._forces.append(self.contact_force())
        force = float(np.linalg.norm(np.mean(self._forces, axis=0)))
        self.peak_force_n = max(self.peak_force_n, force)
        if force > self.force_limit_n:
            self.tripped = f"contact force {force:.0f} N above the {self.force_limit_n:.0f} N limit"
