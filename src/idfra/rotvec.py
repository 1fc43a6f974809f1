"""Rotation vectors of rotation matrices, and rotation matrices of rotation vectors.

The arm's straight-line motions turn the tool about one fixed axis: the rotation vector of
the turn from the start to the target, scaled along the path. These are the formulas of
scipy's ``Rotation`` (the quaternion of a matrix by the largest of its diagonal and trace,
its sign chosen so that the scalar part is not negative; Taylor series below 1e-3 rad), in
plain floats and numpy, so that the robot's modules and the inventory need not import
scipy: its spatial package is most of an ``idfra execute`` process's start-up.
"""

from __future__ import annotations

import math

import numpy as np

_SMALL_ANGLE_RAD = 1e-3  # below this the series replace angle / sin and sin / angle


def matrix_to_quat_xyzw(m: np.ndarray) -> tuple[float, float, float, float]:
    """The unit quaternion (x, y, z, w) of a rotation matrix, by the largest of m00, m11,
    m22 and the trace (the first of equals), as scipy's ``Rotation.from_matrix`` gives it."""
    m00, m01, m02 = float(m[0, 0]), float(m[0, 1]), float(m[0, 2])
    m10, m11, m12 = float(m[1, 0]), float(m[1, 1]), float(m[1, 2])
    m20, m21, m22 = float(m[2, 0]), float(m[2, 1]), float(m[2, 2])
    trace = m00 + m11 + m22
    decision = (m00, m11, m22, trace)
    choice = decision.index(max(decision))
    if choice == 0:
        q = (1 - trace + 2 * m00, m10 + m01, m20 + m02, m21 - m12)
    elif choice == 1:
        q = (m10 + m01, 1 - trace + 2 * m11, m21 + m12, m02 - m20)
    elif choice == 2:
        q = (m20 + m02, m21 + m12, 1 - trace + 2 * m22, m10 - m01)
    else:
        q = (m21 - m12, m02 - m20, m10 - m01, 1 + trace)
    norm = math.sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3])
    return (q[0] / norm, q[1] / norm, q[2] / norm, q[3] / norm)


def matrix_to_rotvec(m: np.ndarray) -> np.ndarray:
    """The rotation vector (axis times angle, rad; angle in [0, π]) of a rotation matrix."""
    x, y, z, w = matrix_to_quat_xyzw(m)
    if w < 0:
        x, y, z, w = -x, -y, -z, -w
    angle = 2 * math.atan2(math.sqrt(x * x + y * y + z * z), w)
    if angle <= _SMALL_ANGLE_RAD:
        angle2 = angle * angle
        scale = 2 + angle2 / 12 + 7 * angle2 * angle2 / 2880
    else:
        scale = angle / math.sin(angle / 2.0)
    return np.array([scale * x, scale * y, scale * z])


def rotvecs_to_matrices(rotvecs: np.ndarray) -> np.ndarray:
    """Rotation matrices (N, 3, 3) of rotation vectors (N, 3)."""
    v = np.asarray(rotvecs, dtype=float)
    angle = np.sqrt(v[:, 0] * v[:, 0] + v[:, 1] * v[:, 1] + v[:, 2] * v[:, 2])[:, None]
    small = angle <= _SMALL_ANGLE_RAD
    angle2 = angle**2
    small_scale = 0.5 - angle2 / 48 + angle2**2 / 3840
    large_scale = np.sin(angle / 2) / np.where(small, 1.0, angle)
    scale = np.where(small, small_scale, large_scale)
    xyz = v * scale
    w = np.cos(angle[:, 0] / 2)
    x, y, z = xyz[:, 0], xyz[:, 1], xyz[:, 2]
    x2, y2, z2, w2 = x * x, y * y, z * z, w * w
    xy, zw, xz, yw, yz, xw = x * y, z * w, x * z, y * w, y * z, x * w
    out = np.empty((len(v), 3, 3))
    out[:, 0, 0] = x2 - y2 - z2 + w2
    out[:, 0, 1] = 2 * (xy - zw)
    out[:, 0, 2] = 2 * (xz + yw)
    out[:, 1, 0] = 2 * (xy + zw)
    out[:, 1, 1] = -x2 + y2 - z2 + w2
    out[:, 1, 2] = 2 * (yz - xw)
    out[:, 2, 0] = 2 * (xz - yw)
    out[:, 2, 1] = 2 * (yz + xw)
    out[:, 2, 2] = -x2 - y2 + z2 + w2
    return out
