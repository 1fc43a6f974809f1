"""When two block orientations look the same: box symmetries, cylinder yaw, orientation error.

A box looks the same after any axis rotation that maps its extents onto themselves; a
cylinder after any turn about its axis (and a flip). Scoring, re-orientation and the
choice of how to hold a block all ask these questions.
"""

from __future__ import annotations

import math

import numpy as np

from idfra.blocks import Shape
from idfra.config import PLACE_TOL_RAD
from idfra.inventory import AXIS_ROTATIONS, yaw_matrix
from idfra.sim.kinematics import rotation_angle
from idfra.sim.robot import tool_yaw
from idfra.sim.world import BlockSpec

Z = np.array([0.0, 0.0, 1.0])
COS_AXIS_TOL = math.cos(PLACE_TOL_RAD)
CYLINDER_YAW_CANDIDATES = 73  # planned cylinder yaws tried when choosing a wrist turn (5° apart)


def wrap_angle(angle: float) -> float:
    """The same angle in [-pi, pi)."""
    return (angle + math.pi) % (2.0 * math.pi) - math.pi


def box_symmetries(extents: tuple[float, float, float], tol: float = 1e-6) -> list[np.ndarray]:
    """Rotations S (block frame) with the box looking the same after R -> R @ S."""
    e = np.asarray(extents)
    return [s for s in AXIS_ROTATIONS if np.all(np.abs(np.abs(s) @ e - e) <= tol)]


def orientation_error(spec: BlockSpec, final: np.ndarray, target: np.ndarray) -> float:
    """Angle (rad) between final and planned orientation, up to the block's symmetry."""
    if spec.shape is Shape.CYLINDER:
        cos = abs(float(final[:, 2] @ target[:, 2]))
        return math.acos(min(1.0, cos))  # yaw-free and flip-symmetric
    return min(float(rotation_angle(final, target @ s)) for s in box_symmetries(spec.extents_m))


def needed_vertical_axis(
    spec: BlockSpec, current: np.ndarray, target: np.ndarray
) -> np.ndarray | None:
    """The block-frame axis that must point up (or down), or None if it already does.

    Args:
        current: the block's world rotation now (3x3).
        target: its planned world rotation (3x3).
    """
    up_now = current.T @ Z
    wanted: np.ndarray = target.T @ Z
    if spec.shape is Shape.CYLINDER:
        options = [wanted]
    else:
        options = [s.T @ wanted for s in box_symmetries(spec.extents_m)]
    if any(abs(float(o @ up_now)) >= COS_AXIS_TOL for o in options):
        return None
    return wanted


def place_orientation(
    spec: BlockSpec, target: np.ndarray, current_tool: np.ndarray, grip: np.ndarray
) -> np.ndarray | None:
    """Planned block rotation (up to symmetry) needing the least wrist turn, tool down.

    Args:
        target: the planned world rotation (3x3).
        current_tool: the tool's world rotation now (3x3).
        grip: the block's pose in the tool frame (4x4).
    Returns None when no symmetric orientation keeps the tool pointing down (the block is
    held on the wrong face).
    """
    if spec.shape is Shape.CYLINDER:
        # yaw-free: keep the block's yaw as held, only its axis must be the planned one
        yaws = np.linspace(-180.0, 180.0, CYLINDER_YAW_CANDIDATES)
        candidates = [target @ yaw_matrix(a) for a in yaws]
    else:
        candidates = [target @ s for s in box_symmetries(spec.extents_m)]
    best, best_cost = None, math.inf
    for rot in candidates:
        tool = rot @ grip[:3, :3].T
        if tool[2, 2] > -0.99:  # the tool must still point down
            continue
        cost = abs(wrap_angle(tool_yaw(tool) - tool_yaw(current_tool)))
        if cost < best_cost:
            best, best_cost = rot, cost
    return best


def split_grasp_yaw(spec: BlockSpec, current: np.ndarray, target: np.ndarray) -> float:
    """Cup yaw at the pick that splits the block's yaw change evenly before and after.

    Args:
        current: the block's world rotation now (3x3).
        target: its planned world rotation (3x3).
    """
    if spec.shape is Shape.CYLINDER:
        return 0.0
    changes = []
    for s in box_symmetries(spec.extents_m):
        rel = (target @ s) @ current.T  # world rotation taking now to planned
        if rel[2, 2] > 0.99:
            changes.append(math.atan2(rel[1, 0], rel[0, 0]))
    if not changes:
        return 0.0
    change = min(changes, key=abs)
    return wrap_angle(-change / 2.0)
