"""Idle stability worlds of this thread, kept with their ground and collision shapes.

Resetting a PyBullet world (``resetSimulation``) costs about as much as a short check's
steps, and building its solver settings and ground again costs more. A closed stability
world is instead emptied of its blocks (``removeBody``) and kept, with its ground, solver
settings and the collision shapes of the blocks it held, for the thread's next world of the
same ``PhysicsParams``: Bullet then simulates the next plan bit for bit as in a fresh world
(the ground is again the first body, the blocks follow in plan order;
tests/test_kept_worlds.py). A world with visual shapes, or one of other parameters, is reset
first; a world open is owned by its ``StabilityWorld`` alone (DESIGN §7). The idle worlds
of a thread that ends are disconnected with it (a Blox-Net task's candidates run in threads
of their own: their clients would otherwise outlive them, megabytes each).
"""

from __future__ import annotations

import threading
import weakref
from dataclasses import dataclass, field

from idfra.blocks import Shape
from idfra.bullet import BulletClient
from idfra.config import KEPT_SHAPES, POOLED_CLIENTS, PhysicsParams

ShapeKey = tuple[Shape, tuple[float, float, float], float]


@dataclass
class KeptWorld:
    """A client, and what it holds between checks: nothing (``params`` None) or a ground
    body of ``params`` and the collision shapes made for its blocks."""

    client: BulletClient
    params: PhysicsParams | None = None
    ground: int = -1
    shapes: dict[ShapeKey, int] = field(default_factory=dict)

    def empty(self) -> None:
        """Reset the world to nothing (the next user builds its ground)."""
        self.client.resetSimulation()
        self.params, self.ground = None, -1
        self.shapes.clear()

    def collision_shape(self, shape: Shape, extents_m: tuple[float, float, float]) -> int | None:
        """The collision shape kept for blocks of this shape and size, or None (make one)."""
        assert self.params is not None, "only a kept world keeps shapes"
        return self.shapes.get((shape, extents_m, self.params.collision_margin_m))

    def keep_shape(self, shape: Shape, extents_m: tuple[float, float, float], sid: int) -> None:
        assert self.params is not None, "only a kept world keeps shapes"
        self.shapes[(shape, extents_m, self.params.collision_margin_m)] = sid


class _ThreadEnd:
    """Dropped with the thread's locals when the thread ends."""


class _Idle(threading.local):
    def __init__(self) -> None:
        self.worlds: list[KeptWorld] = []
        self.end = _ThreadEnd()
        weakref.finalize(self.end, _disconnect, self.worlds)


def _disconnect(worlds: list[KeptWorld]) -> None:
    while worlds:
        worlds.pop().client.disconnect()


_IDLE = _Idle()


def take(params: PhysicsParams, *, keep: bool) -> KeptWorld:
    """An idle world with a ground of ``params`` (when ``keep``: it will be kept again),
    else an empty one (``params`` None: build the ground). Each kind of world keeps its own
    client while fewer than ``POOLED_CLIENTS`` are idle; past that, the one idle longest
    is reset for it."""
    idle = _IDLE.worlds
    for wanted in (params if keep else None, None):
        for i in range(len(idle) - 1, -1, -1):
            if idle[i].params == wanted:
                return idle.pop(i)
    if len(idle) < POOLED_CLIENTS:
        return KeptWorld(BulletClient())
    world = idle.pop(0)
    world.empty()
    return world


def give_back(world: KeptWorld) -> None:
    """Empty ``world`` of everything but its ground (or reset it when it is not to be kept)
    and keep it idle; beyond ``POOLED_CLIENTS`` idle worlds, the oldest is disconnected."""
    client = world.client
    if client.id < 0:
        return
    if world.params is None or len(world.shapes) > KEPT_SHAPES:
        world.empty()
    else:
        bodies = [client.getBodyUniqueId(i) for i in range(client.getNumBodies())]
        for body in bodies:
            if body != world.ground:
                client.removeBody(body)
    idle = _IDLE.worlds
    idle.append(world)
    if len(idle) > POOLED_CLIENTS:
        idle.pop(0).client.disconnect()


def release_all() -> None:
    """Disconnect every idle world of this thread (the next world starts a fresh client)."""
    _disconnect(_IDLE.worlds)


__all__ = ["KeptWorld", "give_back", "release_all", "take"]
