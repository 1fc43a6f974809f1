"""UR5e kinematics from Universal Robots' DH parameters: forward, and analytic inverse.

Frames follow the standard DH convention, ``T(i-1, i) = Rz(q_i) Tz(d_i) Tx(a_i) Rx(alpha_i)``;
our URDF (``assets/ur5e.urdf``) is built from the same table, so joint angles here are the
simulator's joint positions with no offsets. The inverse is the closed form for UR arms
(spherical-offset wrist: up to 8 solutions; K. Hawkins, "Analytic Inverse Kinematics for the
Universal Robots UR-5/UR-10 Arms", 2013), vectorised over many poses, each answer checked by
forward kinematics against ``IK_POSITION_TOL_M`` and ``IK_ORIENTATION_TOL_RAD``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from idfra.config import (
    IK_ORIENTATION_TOL_RAD,
    IK_POSITION_TOL_M,
    SUCTION_TOOL_LENGTH_M,
    UR5E_DH_A,
    UR5E_DH_ALPHA,
    UR5E_DH_D,
    UR5E_JOINT_LIMITS_RAD,
)

D = np.asarray(UR5E_DH_D)
A = np.asarray(UR5E_DH_A)
ALPHA = np.asarray(UR5E_DH_ALPHA)
LIMITS = np.asarray(UR5E_JOINT_LIMITS_RAD)
N_JOINTS = 6


def dh_transform(theta: np.ndarray, d: float, a: float, alpha: float) -> np.ndarray:
    """``Rz(theta) Tz(d) Tx(a) Rx(alpha)`` for an array of angles: shape (..., 4, 4)."""
    theta = np.asarray(theta, dtype=float)
    ct, st = np.cos(theta), np.sin(theta)
    ca, sa = np.cos(alpha), np.sin(alpha)
    out = np.zeros((*theta.shape, 4, 4))
    out[..., 0, 0] = ct
    out[..., 0, 1] = -st * ca
    out[..., 0, 2] = st * sa
    out[..., 0, 3] = a * ct
    out[..., 1, 0] = st
    out[..., 1, 1] = ct * ca
    out[..., 1, 2] = -ct * sa
    out[..., 1, 3] = a * st
    out[..., 2, 1] = sa
    out[..., 2, 2] = ca
    out[..., 2, 3] = d
    out[..., 3, 3] = 1.0
    return out


def translation_z(length: float) -> np.ndarray:
    out = np.eye(4)
    out[2, 3] = length
    return out


TOOL = translation_z(SUCTION_TOOL_LENGTH_M)  # tool0 -> suction_tip
TOOL_INV = translation_z(-SUCTION_TOOL_LENGTH_M)


def forward_all(q: np.ndarray) -> np.ndarray:
    """Base->frame i for i = 1..6: shape (..., 6, 4, 4)."""
    q = np.asarray(q, dtype=float)
    frames = np.empty((*q.shape[:-1], N_JOINTS, 4, 4))
    current = np.broadcast_to(np.eye(4), (*q.shape[:-1], 4, 4))
    for i in range(N_JOINTS):
        current = current @ dh_transform(q[..., i], D[i], A[i], ALPHA[i])
        frames[..., i, :, :] = current
    return frames


def forward(q: np.ndarray) -> np.ndarray:
    """Pose of ``tool0`` (the flange) in the base frame: shape (..., 4, 4)."""
    return forward_all(q)[..., -1, :, :]


def forward_tip(q: np.ndarray) -> np.ndarray:
    """Pose of ``suction_tip`` in the base frame."""
    pose: np.ndarray = forward(q) @ TOOL
    return pose


def rotation_angle(r_a: np.ndarray, r_b: np.ndarray) -> np.ndarray:
    """Angle (rad) of the rotation between two orientations, for stacks of 3x3 matrices."""
    rel = np.swapaxes(r_a, -1, -2) @ r_b
    cos = (np.trace(rel, axis1=-2, axis2=-1) - 1.0) / 2.0
    return np.asarray(np.arccos(np.clip(cos, -1.0, 1.0)), dtype=float)


def _solve_all(t06: np.ndarray) -> np.ndarray:
    """Every closed-form solution for flange poses (N, 4, 4): (N, 8, 6), NaN where none."""
    n = t06.shape[0]
    d1, a2, a3, d4, d5, d6 = D[0], A[1], A[2], D[3], D[4], D[5]
    out = np.full((n, 8, 6), np.nan)
    p06 = t06[:, :3, 3]
    p05 = p06 - d6 * t06[:, :3, 2]
    r05 = np.hypot(p05[:, 0], p05[:, 1])
    psi = np.arctan2(p05[:, 1], p05[:, 0])
    with np.errstate(invalid="ignore", divide="ignore"):
        phi = np.arccos(d4 / r05)
        t60 = np.linalg.inv(t06)
        for s1, sign1 in enumerate((1.0, -1.0)):
            q1 = psi + sign1 * phi + np.pi / 2.0
            c1, sn1 = np.cos(q1), np.sin(q1)
            arg5 = (p06[:, 0] * sn1 - p06[:, 1] * c1 - d4) / d6
            arg5 = np.where(np.abs(arg5) <= 1.0 + 1e-9, np.clip(arg5, -1.0, 1.0), np.nan)
            for s5, sign5 in enumerate((1.0, -1.0)):
                q5 = sign5 * np.arccos(arg5)
                sin5 = np.sin(q5)
                singular = np.abs(sin5) < 1e-8
                safe5 = np.where(singular, 1.0, sin5)
                q6 = np.arctan2(
                    (-t60[:, 1, 0] * sn1 + t60[:, 1, 1] * c1) / safe5,
                    (t60[:, 0, 0] * sn1 - t60[:, 0, 1] * c1) / safe5,
                )
                q6 = np.where(singular, 0.0, q6)  # wrist singularity: any q6, keep 0
                t01 = dh_transform(q1, d1, 0.0, ALPHA[0])
                t45 = dh_transform(q5, d5, 0.0, ALPHA[4])
                t56 = dh_transform(q6, d6, 0.0, ALPHA[5])
                t14 = np.linalg.inv(t01) @ t06 @ np.linalg.inv(t45 @ t56)
                # joints 2-4 are parallel to frame 1's z: a planar arm in frame 1's x-y
                p14x, p14y = t14[:, 0, 3], t14[:, 1, 3]
                reach = np.hypot(p14x, p14y)
                arg3 = (reach**2 - a2**2 - a3**2) / (2.0 * a2 * a3)
                arg3 = np.where(np.abs(arg3) <= 1.0 + 1e-9, np.clip(arg3, -1.0, 1.0), np.nan)
                for s3, sign3 in enumerate((1.0, -1.0)):
                    q3 = sign3 * np.arccos(arg3)
                    q2 = np.arctan2(p14y, p14x) - np.arctan2(a3 * np.sin(q3), a2 + a3 * np.cos(q3))
                    t12 = dh_transform(q2, 0.0, a2, 0.0)
                    t23 = dh_transform(q3, 0.0, a3, 0.0)
                    t34 = np.linalg.inv(t12 @ t23) @ t14
                    q4 = np.arctan2(t34[:, 1, 0], t34[:, 0, 0])
                    k = s1 * 4 + s5 * 2 + s3
                    out[:, k] = np.stack([q1, q2, q3, q4, q5, q6], axis=-1)
    return out


def _wrap_near(candidates: np.ndarray, reference: np.ndarray) -> np.ndarray:
    """Shift each angle by multiples of 2π to lie nearest the reference (within limits)."""
    shifted = reference + np.remainder(candidates - reference + np.pi, 2.0 * np.pi) - np.pi
    # if the nearest copy breaks a limit, the copy one turn towards zero may not
    over = shifted > LIMITS
    shifted = np.where(over, shifted - 2.0 * np.pi, shifted)
    under = shifted < -LIMITS
    return np.asarray(np.where(under, shifted + 2.0 * np.pi, shifted), dtype=float)


@dataclass(frozen=True)
class IKResult:
    """Joint solutions for a sequence of tip poses, nearest-first from a start configuration."""

    joints: np.ndarray  # (N, 6)
    ok: np.ndarray  # (N,) bool: verified by FK within tolerance
    position_error_m: np.ndarray  # (N,)
    orientation_error_rad: np.ndarray  # (N,)

    @property
    def all_ok(self) -> bool:
        return bool(np.all(self.ok))


# Weights of joint motion when choosing among solutions: big joints cost more to move.
_JOINT_WEIGHTS = np.array([2.0, 2.0, 1.5, 1.0, 1.0, 0.5])


def solve_tip_path(
    tip_poses: np.ndarray, start: np.ndarray, *, max_jump_rad: float = 0.6
) -> IKResult:
    """Inverse kinematics for consecutive tip poses, following the branch nearest ``start``.

    Args:
        tip_poses: (N, 4, 4) desired ``suction_tip`` poses in the base frame.
        start: (6,) the configuration the path continues from.
        max_jump_rad: a step between consecutive solutions larger than this (a branch
            flip) marks the pose as failed.
    """
    tip_poses = np.asarray(tip_poses, dtype=float).reshape(-1, 4, 4)
    flange = tip_poses @ TOOL_INV
    solutions = _solve_all(flange)
    joints, chosen_ok = _follow_branch(solutions, start, max_jump_rad)
    reached = forward_tip(joints)
    pos_err = np.linalg.norm(reached[:, :3, 3] - tip_poses[:, :3, 3], axis=1)
    rot_err = rotation_angle(reached[:, :3, :3], tip_poses[:, :3, :3])
    ok = chosen_ok & (pos_err <= IK_POSITION_TOL_M) & (rot_err <= IK_ORIENTATION_TOL_RAD)
    return IKResult(joints, ok, pos_err, rot_err)


def _follow_branch(
    solutions: np.ndarray, start: np.ndarray, max_jump_rad: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per pose, the solution (wrapped as ``_wrap_near`` wraps it) that moves the joints
    least from the previous choice, weighted by ``_JOINT_WEIGHTS`` (the first of equals);
    the previous choice again where none is within the limits. Whether each choice moved no
    joint more than ``max_jump_rad`` (the first always counts as such).

    One pose depends on the choice before it, so this is a loop over the poses; it runs in
    plain floats (eight candidates of six angles are too few for numpy to pay off).
    """
    two_pi, pi = 2.0 * math.pi, math.pi
    limits = [float(v) for v in LIMITS]
    bounds = [v + 1e-9 for v in limits]
    weights = [float(v) for v in _JOINT_WEIGHTS]
    previous = [float(v) for v in start]
    rows: list[list[float]] = []
    jumps_ok: list[bool] = []
    finite = np.isfinite(solutions).all(axis=2).tolist()
    for i, candidates in enumerate(solutions.tolist()):
        best: list[float] | None = None
        best_cost = math.inf
        for candidate, exists in zip(candidates, finite[i], strict=True):
            if not exists:
                continue
            shifted = []
            cost = 0.0
            for c, p, limit, bound, w in zip(
                candidate, previous, limits, bounds, weights, strict=True
            ):
                v = p + (c - p + pi) % two_pi - pi
                if v > limit:
                    v -= two_pi
                if v < -limit:
                    v += two_pi
                if abs(v) > bound:
                    break
                shifted.append(v)
                cost += abs(v - p) * w
            else:
                if cost < best_cost:
                    best, best_cost = shifted, cost
        if best is None:
            rows.append(previous)
            jumps_ok.append(False)
            continue
        jump = max(abs(v - p) for v, p in zip(best, previous, strict=True))
        jumps_ok.append(jump <= max_jump_rad or i == 0)
        rows.append(best)
        previous = best
    joints = np.array(rows, dtype=float).reshape(-1, N_JOINTS)
    return joints, np.array(jumps_ok, dtype=bool)


def solve_tip(tip_pose: np.ndarray, near: np.ndarray) -> np.ndarray | None:
    """One tip pose: the verified solution nearest ``near``, or None when none exists."""
    result = solve_tip_path(tip_pose[None], near, max_jump_rad=np.inf)
    return result.joints[0] if result.all_ok else None


def solutions_tip(tip_pose: np.ndarray, near: np.ndarray) -> list[np.ndarray]:
    """Every verified solution for one tip pose, each angle wrapped nearest ``near``."""
    flange = (np.asarray(tip_pose, dtype=float) @ TOOL_INV)[None]
    out = []
    for cand in _wrap_near(_solve_all(flange)[0], np.asarray(near, dtype=float)):
        if not np.all(np.isfinite(cand)) or np.any(np.abs(cand) > LIMITS + 1e-9):
            continue
        reached = forward_tip(cand)
        if (
            np.linalg.norm(reached[:3, 3] - tip_pose[:3, 3]) <= IK_POSITION_TOL_M
            and rotation_angle(reached[:3, :3], tip_pose[:3, :3]) <= IK_ORIENTATION_TOL_RAD
        ):
            out.append(cand)
    return out


def lowest_joint_z(q: np.ndarray) -> float:
    """Height of the lowest of the elbow, wrist-1 and wrist-2 joint centres."""
    frames = forward_all(q)
    return float(frames[1:4, 2, 3].min())


def solve_tip_high(tip_pose: np.ndarray, near: np.ndarray) -> np.ndarray | None:
    """The verified solution that keeps elbow and wrist highest (for low, sideways cups)."""
    options = solutions_tip(tip_pose, near)
    if not options:
        return None
    return max(options, key=lowest_joint_z)
