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

import math
from collections import deque
from collections.abc import Callable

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
        self._window = window
        self._forces: deque[tuple[float, float, float]] = deque()
        self._sum = (0.0, 0.0, 0.0)
        world.add_step_hook(PROTECTIVE_STOP_CHECK_STEPS, self._check)

    def contact_force(self) -> tuple[float, float, float]:
        """The summed contact force on the arm and the held block from everything else (N)."""
        cid = self.world.cid
        held = self.held()
        fx = fy = fz = 0.0
        for body in (self.robot, held):
            if body is None:
                continue
            for point in pybullet.getContactPoints(bodyA=body, physicsClientId=cid):
                other = point[2]
                if other == self.robot or other == held:
                    continue  # the cup on the block it holds
                (nx, ny, nz), normal = point[7], point[9]
                # PyBullet turns the normal towards ``body`` but gives the friction as the
                # force on the pair's first-made body, whichever was asked for; this world
                # removes no body, so that is the one of the lower id
                side = 1.0 if body < other else -1.0
                (ax, ay, az), first = point[11], side * point[10]
                (bx, by, bz), second = point[13], side * point[12]
                fx += normal * nx + first * ax + second * bx
                fy += normal * ny + first * ay + second * by
                fz += normal * nz + first * az + second * bz
        return fx, fy, fz

    def _check(self, _steps: int) -> None:
        if self.tripped is not None:
            return
        sample = self.contact_force()
        self._forces.append(sample)
        sx, sy, sz = self._sum
        sx, sy, sz = sx + sample[0], sy + sample[1], sz + sample[2]
        if len(self._forces) > self._window:
            ox, oy, oz = self._forces.popleft()
            sx, sy, sz = sx - ox, sy - oy, sz - oz
        self._sum = (sx, sy, sz)
        force = math.sqrt(sx * sx + sy * sy + sz * sz) / len(self._forces)
        self.peak_force_n = max(self.peak_force_n, force)
        if force > self.force_limit_n:
            self.tripped = f"contact force {force:.0f} N above the {self.force_limit_n:.0f} N limit"
