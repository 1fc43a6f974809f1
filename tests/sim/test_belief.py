"""The closed-loop robot's belief of block poses: reads fused, a moved block read anew."""

from __future__ import annotations

import math

import numpy as np

from idfra.config import (
    PERCEPTION_GATE_FLOOR_M,
    PERCEPTION_GATE_FLOOR_RAD,
    PERCEPTION_GATE_SIGMAS,
)
from idfra.inventory import yaw_matrix
from idfra.sim.belief import PoseBelief
from idfra.sim.world import pose_matrix

SIGMA_M = 0.004
SIGMA_RAD = 0.01


def _camera(reads: list[tuple[float, float, float]]) -> PoseBelief:
    """A belief over one body (1) whose camera returns ``reads`` (x m, y m, yaw deg) in turn;
    height 0.05 m, upright."""
    queue = list(reads)

    def read(body: int) -> np.ndarray:
        assert body == 1
        x, y, yaw = queue.pop(0)
        return pose_matrix((x, y, 0.05), yaw_matrix(yaw))

    return PoseBelief(read, SIGMA_M, SIGMA_RAD, max_reads=3)


def _xy_yaw(pose: np.ndarray) -> tuple[float, float, float]:
    return (
        round(float(pose[0, 3]), 6),
        round(float(pose[1, 3]), 6),
        round(math.degrees(math.atan2(pose[1, 0], pose[0, 0])), 6),
    )


def test_reads_of_a_still_block_are_averaged():
    belief = _camera([(0.100, 0.0, 0.0), (0.104, 0.002, 0.4), (0.102, -0.005, -0.1)])
    assert _xy_yaw(belief.observe(1)) == (0.1, 0.0, 0.0)
    assert _xy_yaw(belief.observe(1)) == (0.102, 0.001, 0.2)
    assert _xy_yaw(belief.observe(1)) == (0.102, -0.001, 0.1)
    assert belief.reads(1) == 3 and belief.restarts == 0


def test_the_count_of_fused_reads_is_capped():
    belief = _camera([(0.0, 0.0, 0.0)] * 3 + [(0.004, 0.0, 0.0)])
    for _ in range(3):
        belief.observe(1)
    # capped at 3: the fourth read weighs a quarter, not a fifth
    assert _xy_yaw(belief.observe(1))[0] == 0.001 and belief.reads(1) == 3


def test_a_read_beyond_the_gate_starts_the_estimate_again():
    # after one read the difference of two reads has sqrt(2) sigma: the gate is 3 of those
    gate = PERCEPTION_GATE_SIGMAS * math.sqrt(2.0) * SIGMA_M + PERCEPTION_GATE_FLOOR_M
    inside = _camera([(0.0, 0.0, 0.0), (gate - 1e-6, 0.0, 0.0)])
    inside.observe(1)
    assert inside.observe(1)[0, 3] < gate / 2 + 1e-6 and inside.reads(1) == 2
    outside = _camera([(0.0, 0.0, 0.0), (gate + 1e-6, 0.0, 0.0)])
    outside.observe(1)
    assert _xy_yaw(outside.observe(1))[0] == round(gate + 1e-6, 6)
    assert outside.reads(1) == 1 and outside.restarts == 1


def test_a_turn_beyond_the_gate_starts_the_estimate_again():
    belief = _camera([(0.0, 0.0, 0.0), (0.0, 0.0, 10.0)])
    belief.observe(1)
    assert _xy_yaw(belief.observe(1))[2] == 10.0 and belief.restarts == 1


def test_the_gate_narrows_as_reads_are_fused_and_every_restart_is_counted():
    # after two reads the difference of a read and the estimate has sqrt(1 + 1/2) sigma
    gate = PERCEPTION_GATE_SIGMAS * math.sqrt(1.5) * SIGMA_M + PERCEPTION_GATE_FLOOR_M
    inside = _camera([(0.0, 0.0, 0.0)] * 2 + [(gate - 1e-6, 0.0, 0.0)])
    for _ in range(3):
        inside.observe(1)
    assert inside.reads(1) == 3 and inside.restarts == 0
    outside = _camera([(0.0, 0.0, 0.0)] * 2 + [(gate + 1e-6, 0.0, 0.0), (-gate, 0.0, 0.0)])
    for _ in range(4):
        outside.observe(1)
    # the far read restarts the estimate, and a read as far on the other side again
    assert outside.reads(1) == 1 and outside.restarts == 2


def test_a_turn_within_the_gates_floor_is_fused():
    # the turn gate after one read: 3 x sqrt(2) sigma plus the floor for settling
    gate_deg = math.degrees(
        PERCEPTION_GATE_SIGMAS * math.sqrt(2.0) * SIGMA_RAD + PERCEPTION_GATE_FLOOR_RAD
    )
    inside = _camera([(0.0, 0.0, 0.0), (0.0, 0.0, gate_deg - 0.01)])
    inside.observe(1)
    assert _xy_yaw(inside.observe(1))[2] == round((gate_deg - 0.01) / 2, 6)
    assert inside.reads(1) == 2 and inside.restarts == 0


def test_a_carried_block_keeps_its_reads_where_the_arm_set_it_down():
    belief = _camera([(0.0, 0.0, 0.0), (0.002, 0.0, 0.0), (0.302, 0.1, 0.0)])
    belief.observe(1)
    belief.observe(1)
    assert belief.lift(1) == 2 and belief.reads(1) == 0
    belief.carried(1, pose_matrix((0.3, 0.1, 0.05), yaw_matrix(0.0)), 2)
    # the read where it was set down is fused with the two it was held by
    assert _xy_yaw(belief.observe(1)) == (round(0.3 + 0.002 / 3, 6), 0.1, 0.0)
    assert belief.reads(1) == 3


def test_a_block_with_no_reads_set_down_has_no_estimate():
    belief = _camera([(0.5, 0.0, 0.0)])
    assert belief.lift(1) == 0
    belief.carried(1, pose_matrix((0.0, 0.0, 0.05), yaw_matrix(0.0)), 0)
    assert belief.reads(1) == 0 and _xy_yaw(belief.observe(1)) == (0.5, 0.0, 0.0)


def test_a_block_held_by_a_single_read_is_set_down_with_an_estimate_of_one_read():
    belief = _camera([(0.302, 0.1, 0.0)])
    belief.carried(1, pose_matrix((0.3, 0.1, 0.05), yaw_matrix(0.0)), 1)
    assert belief.reads(1) == 1
    # the read where it was set down weighs as much as the one it was held by
    assert _xy_yaw(belief.observe(1)) == (0.301, 0.1, 0.0)
    assert belief.reads(1) == 2
