"""PyBullet clients that own their world (DESIGN §7) and print nothing on stdout.

PyBullet writes banners from C (``pybullet build time``, ``argv[0]=``) straight to the
process's file descriptors, which would corrupt ``--json`` output; they are silenced here.
"""

from __future__ import annotations

import contextlib
import functools
import os
from collections.abc import Iterator
from typing import Any


@contextlib.contextmanager
def _quiet_fds() -> Iterator[None]:
    saved = [os.dup(1), os.dup(2)]
    devnull = os.open(os.devnull, os.O_WRONLY)
    try:
        os.dup2(devnull, 1)
        os.dup2(devnull, 2)
        yield
    finally:
        os.dup2(saved[0], 1)
        os.dup2(saved[1], 2)
        for fd in (*saved, devnull):
            os.close(fd)


with _quiet_fds():
    import pybullet


class BulletClient:
    """A DIRECT-mode PyBullet world; every pybullet function, bound to this world."""

    def __init__(self) -> None:
        with _quiet_fds():
            self.id: int = pybullet.connect(pybullet.DIRECT)
        if self.id < 0:
            raise RuntimeError("PyBullet could not start a DIRECT physics server")

    def __getattr__(self, name: str) -> Any:
        attribute = getattr(pybullet, name)
        if callable(attribute):
            bound = functools.partial(attribute, physicsClientId=self.id)
            self.__dict__[name] = bound  # found directly from now on (a check calls many)
            return bound
        return attribute

    def disconnect(self) -> None:
        if self.id >= 0:
            pybullet.disconnect(physicsClientId=self.id)
            self.id = -1
            # a bound function would reach whatever world takes this id next
            self.__dict__ = {"id": -1}

    def __enter__(self) -> BulletClient:
        return self

    def __exit__(self, *exc: object) -> None:
        self.disconnect()


__all__ = ["BulletClient", "pybullet"]
