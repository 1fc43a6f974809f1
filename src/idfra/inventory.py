"""Inventory: which real block each plan block is, how it must be turned, what is missing.

DESIGN §3: a plan block's dimensions are its extents after yaw; the block type whose
dimensions are the same multiset (within ``DIM_MATCH_TOL_MM``) realises it, turned by
the smallest multiple-of-90° rotation that maps its own axes onto the requested extents.
Instances are named ``{X}x{Y}x{Z}-{shape}_{n}`` with the type's own dimensions and n the
1-based use count in plan order; a use beyond the count, or a size no type has, is missing.
"""

from __future__ import annotations

import itertools
import math
import warnings
from collections import Counter
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from idfra.blocks import BlockSet, BlockType, Shape, size_label
from idfra.config import DIM_MATCH_TOL_MM
from idfra.plan import AssemblyPlan, PlacedBlock
from idfra.rotvec import matrix_to_quat_xyzw


def _axis_rotations() -> list[np.ndarray]:
    """The 24 proper rotations that map coordinate axes onto coordinate axes."""
    rotations = []
    for perm in itertools.permutations(range(3)):
        for signs in itertools.product((1.0, -1.0), repeat=3):
            matrix = np.zeros((3, 3))
            for row, col in enumerate(perm):
                matrix[row, col] = signs[row]
            if np.linalg.det(matrix) > 0:
                rotations.append(matrix)

    # smallest turn first; among equals, those that keep the block's z axis up
    def cost(m: np.ndarray) -> tuple[float, int]:
        angle = float(np.arccos(np.clip((np.trace(m) - 1.0) / 2.0, -1.0, 1.0)))
        return (round(angle, 6), 0 if m[2, 2] == 1.0 else 1)

    return sorted(rotations, key=cost)


AXIS_ROTATIONS = _axis_rotations()


def realising_rotation(
    own_extents: tuple[float, float, float],
    requested: tuple[float, float, float],
    tol: float = DIM_MATCH_TOL_MM,
) -> np.ndarray | None:
    """The smallest axis rotation R with |R| @ own == requested, or None.

    Args:
        own_extents: the block type's x, y, z extents in its own frame.
        requested: the extents the plan asks for along the block's yawed x, y, z axes.
    """
    own = np.asarray(own_extents, dtype=float)
    want = np.asarray(requested, dtype=float)
    for rotation in AXIS_ROTATIONS:
        if np.all(np.abs(np.abs(rotation) @ own - want) <= tol):
            return rotation.copy()
    return None


def yaw_matrix(yaw_deg: float) -> np.ndarray:
    c, s = np.cos(np.radians(yaw_deg)), np.sin(np.radians(yaw_deg))
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class AllocatedBlock:
    """A plan block bound to a real block (or marked missing).

    ``base_rotation`` maps the block type's own axes to the plan block's axes before yaw,
    so the block's orientation in the plan frame is ``Rz(yaw) @ base_rotation``.
    """

    index: int
    block_type: BlockType | None
    instance: str
    missing: bool
    base_rotation: np.ndarray
    yaw_deg: float

    @property
    def orientation(self) -> np.ndarray:
        rotation: np.ndarray = yaw_matrix(self.yaw_deg) @ self.base_rotation
        return rotation

    @property
    def rotation_deg(self) -> tuple[float, float, float]:
        """Extrinsic x-y-z Euler angles (roll, pitch, yaw) in degrees, as PyBullet uses."""
        return rotations_deg([self])[0]

    @property
    def quaternion_xyzw(self) -> tuple[float, float, float, float]:
        return matrix_to_quat_xyzw(self.orientation)

    @property
    def needs_reorientation(self) -> bool:
        """True when the block must be laid down or stood up (its z axis is not up)."""
        return bool(abs(self.base_rotation[2, 2] - 1.0) > 1e-9)


def rotations_deg(blocks: Sequence[AllocatedBlock]) -> list[tuple[float, float, float]]:
    """``AllocatedBlock.rotation_deg`` of every block, in one conversion."""
    if not blocks:
        return []
    orientations = [b.orientation for b in blocks]
    if all(_about_z(m) for m in orientations):
        # a turn about z alone: its yaw, as scipy's conversion gives it after rounding
        return [
            (0.0, 0.0, _clean(math.degrees(math.atan2(m[1, 0], m[0, 0])))) for m in orientations
        ]
    # imported here: scipy's spatial package is most of a robot process's start-up
    from scipy.spatial.transform import Rotation

    with warnings.catch_warnings():  # a laid-down block sits at pitch ±90°: gimbal lock
        warnings.simplefilter("ignore", UserWarning)
        euler = Rotation.from_matrix(np.stack(orientations)).as_euler("xyz", degrees=True)
    return [(_clean(roll), _clean(pitch), _clean(yaw)) for roll, pitch, yaw in euler]


def _about_z(rotation: np.ndarray) -> bool:
    """The rotation turns about the z axis alone (its z axis stays up)."""
    m = rotation
    return bool(m[2, 2] == 1.0 and m[0, 2] == m[1, 2] == m[2, 0] == m[2, 1] == 0.0)


def _clean(angle: float) -> float:
    value = round(float(angle), 6)
    return 0.0 if value == 0 else value


@dataclass(frozen=True)
class Allocation:
    blocks: list[AllocatedBlock]
    missing_blocks: list[str]

    @property
    def placed(self) -> list[AllocatedBlock]:
        return [b for b in self.blocks if not b.missing]


def match_type(block: PlacedBlock, blockset: BlockSet) -> tuple[BlockType, np.ndarray] | None:
    """The block type that realises this plan block, with its base rotation."""
    requested = block.extents_mm
    for block_type in blockset.types:
        if block_type.shape is not block.shape:
            continue
        if block.shape is Shape.CYLINDER:
            # cylinders stay upright: diameter and height must match as they are
            if all(
                abs(a - b) <= DIM_MATCH_TOL_MM
                for a, b in zip(block_type.extents_mm, requested, strict=True)
            ):
                return block_type, np.eye(3)
            continue
        rotation = realising_rotation(block_type.extents_mm, requested)
        if rotation is not None:
            return block_type, rotation
    return None


def allocate(plan: AssemblyPlan, blockset: BlockSet) -> Allocation:
    """Bind every plan block, in plan order, to an instance of a block type."""
    uses: Counter[str] = Counter()
    blocks: list[AllocatedBlock] = []
    missing: list[str] = []
    for index, block in enumerate(plan.blocks):
        matched = match_type(block, blockset)
        if matched is None:
            label = size_label(block.extents_mm, block.shape)
            uses[label] += 1
            instance = f"{label}_{uses[label]}"
            blocks.append(AllocatedBlock(index, None, instance, True, np.eye(3), block.yaw))
            missing.append(instance)
            continue
        block_type, rotation = matched
        uses[block_type.key] += 1
        n = uses[block_type.key]
        instance = f"{block_type.label}_{n}"
        is_missing = n > block_type.count
        blocks.append(AllocatedBlock(index, block_type, instance, is_missing, rotation, block.yaw))
        if is_missing:
            missing.append(instance)
    return Allocation(blocks=blocks, missing_blocks=missing)
