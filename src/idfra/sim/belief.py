"""What the closed-loop robot believes of each block's pose: every camera read of it, fused.

A camera read has Gaussian noise on x, y and yaw, drawn anew each time. The closed-loop
robot keeps, per block, the mean of the reads it took since it last lost track of the
block, so each read narrows the estimate (by the square root of their count, up to
``PERCEPTION_FUSE_MAX_READS``). A block the arm carried and set down keeps its estimate,
carried through the motion: it lies where the arm put it, as far as the robot knows where
it held it (``carried``). A read that disagrees with the estimate by more than
``PERCEPTION_GATE_SIGMAS`` standard deviations of the difference (plus a floor for the
millimetre a block can shift as it settles) says the block moved: the estimate starts
again from that read. Height and tilt are read without noise and always taken from the
newest read.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from idfra.config import (
    PERCEPTION_FUSE_MAX_READS,
    PERCEPTION_GATE_FLOOR_M,
    PERCEPTION_GATE_FLOOR_RAD,
    PERCEPTION_GATE_SIGMAS,
)
from idfra.inventory import yaw_matrix
from idfra.sim.kinematics import rotation_angle


@dataclass
class _Estimate:
    pose: np.ndarray  # 4x4, world frame
    reads: int  # the reads it is the mean of


def _yaw_between(a: np.ndarray, b: np.ndarray) -> float:
    """The turn about the vertical that takes rotation ``b`` to ``a`` (rad)."""
    rel = a @ b.T
    return math.atan2(rel[1, 0], rel[0, 0])


class PoseBelief:
    """Fused reads of block poses from one noisy camera (``read``)."""

    def __init__(
        self,
        read: Callable[[int], np.ndarray],
        sigma_m: float,
        sigma_rad: float,
        *,
        max_reads: int = PERCEPTION_FUSE_MAX_READS,
    ) -> None:
        """Args:
        read: one camera read of a body's pose (4x4), noisy in x, y and yaw.
        sigma_m, sigma_rad: the read's standard deviation in x and y, and in yaw.
        """
        self.read = read
        self.sigma_m = sigma_m
        self.sigma_rad = sigma_rad
        self.max_reads = max_reads
        self._estimates: dict[int, _Estimate] = {}
        self.restarts = 0  # reads that said a block had moved

    def reads(self, body: int) -> int:
        """How many reads the estimate of ``body`` fuses (0: none)."""
        estimate = self._estimates.get(body)
        return 0 if estimate is None else estimate.reads

    def observe(self, body: int) -> np.ndarray:
        """Read ``body`` once and return the fused estimate of its pose."""
        new = self.read(body)
        old = self._estimates.get(body)
        if old is None or not self._agrees(new, old):
            self.restarts += old is not None
            self._estimates[body] = _Estimate(new.copy(), 1)
            return new.copy()
        n = old.reads
        pose = new.copy()
        pose[:2, 3] = (n * old.pose[:2, 3] + new[:2, 3]) / (n + 1)
        turn = _yaw_between(new[:3, :3], old.pose[:3, :3])
        pose[:3, :3] = yaw_matrix(math.degrees(-turn * n / (n + 1))) @ new[:3, :3]
        self._estimates[body] = _Estimate(pose, min(n + 1, self.max_reads))
        return pose.copy()

    def _agrees(self, new: np.ndarray, old: _Estimate) -> bool:
        """Is ``new`` a read of the block where the estimate has it?"""
        spread = PERCEPTION_GATE_SIGMAS * math.sqrt(1.0 + 1.0 / old.reads)
        shift = float(np.linalg.norm(new[:2, 3] - old.pose[:2, 3]))
        turned = float(rotation_angle(new[:3, :3], old.pose[:3, :3]))
        return (
            shift <= spread * self.sigma_m + PERCEPTION_GATE_FLOOR_M
            and turned <= spread * self.sigma_rad + PERCEPTION_GATE_FLOOR_RAD
        )

    def lift(self, body: int) -> int:
        """The arm takes ``body``: forget where it was; the reads its estimate fused."""
        estimate = self._estimates.pop(body, None)
        return 0 if estimate is None else estimate.reads

    def carried(self, body: int, pose: np.ndarray, reads: int) -> None:
        """The arm set ``body`` down at ``pose`` (where it believes it held it): an estimate
        as good as the ``reads`` it held it by."""
        if reads > 0:
            self._estimates[body] = _Estimate(pose.copy(), min(reads, self.max_reads))
