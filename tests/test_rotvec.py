"""The rotation-vector formulas give scipy's ``Rotation`` results to the last bit."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.rotvec import matrix_to_quat_xyzw, matrix_to_rotvec, rotvecs_to_matrices

AXES = [(0, 0, 1), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0.3, -0.2, 0.9), (-1, 0, 0)]
ANGLES = [0.0, 1e-5, 1e-3, 0.5, math.pi / 2, math.pi - 1e-4, math.pi - 1e-9, math.pi]


def _matrices() -> list[np.ndarray]:
    out = list(Rotation.random(300, random_state=2).as_matrix())
    for axis in AXES:
        unit = np.asarray(axis, dtype=float) / np.linalg.norm(axis)
        for angle in ANGLES:
            turn = Rotation.from_rotvec(unit * angle).as_matrix()
            out += [turn, turn.T @ Rotation.from_rotvec(unit * 0.1).as_matrix()]
    return out


@pytest.mark.parametrize("case", range(3))
def test_matrix_to_rotvec_and_quaternion_are_scipys_to_the_bit(case):
    matrices = _matrices()[case::3]
    for m in matrices:
        assert np.array_equal(matrix_to_rotvec(m), Rotation.from_matrix(m).as_rotvec())
        assert np.array_equal(matrix_to_quat_xyzw(m), Rotation.from_matrix(m).as_quat())


def test_rotvecs_to_matrices_are_scipys_to_the_bit_small_and_large():
    rng = np.random.default_rng(1)
    scales = rng.choice([0.0, 1e-6, 1e-4, 1e-2, 1.0, 3.0], size=(600, 1))
    vectors = rng.normal(size=(600, 3)) * scales
    assert np.sum(np.linalg.norm(vectors, axis=1) <= 1e-3) > 100  # the series branch
    assert np.sum(np.linalg.norm(vectors, axis=1) > 1e-3) > 100  # the sine branch
    assert np.array_equal(rotvecs_to_matrices(vectors), Rotation.from_rotvec(vectors).as_matrix())


def test_a_half_turn_keeps_its_axis_and_the_identity_has_none():
    half = Rotation.from_rotvec([0.0, 0.0, math.pi]).as_matrix()
    assert np.allclose(np.abs(matrix_to_rotvec(half)), [0.0, 0.0, math.pi])
    assert np.array_equal(matrix_to_rotvec(np.eye(3)), [0.0, 0.0, 0.0])
    assert np.array_equal(rotvecs_to_matrices(np.zeros((1, 3)))[0], np.eye(3))
