"""What the robot is asked to build: one task per plan block, in world coordinates."""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from idfra.blocks import BlockSet
from idfra.config import TABLE_CENTER_M
from idfra.geometry import resolve_heights
from idfra.inventory import allocate
from idfra.plan import AssemblyPlan
from idfra.sim.world import BlockSpec, pose_matrix


@dataclass(frozen=True)
class BlockTask:
    """One plan block as the robot sees it."""

    index: int
    name: str
    instance: str | None
    planned_mm: tuple[float, float, float]
    spec: BlockSpec | None = None  # None when missing
    target: np.ndarray | None = None  # 4x4 world pose of the block centre


def plan_to_world(x_mm: float, y_mm: float, z_mm: float) -> np.ndarray:
    """A plan position (mm, build-area frame) as a world point (m)."""
    return np.array(
        [x_mm / 1000.0 + TABLE_CENTER_M[0], y_mm / 1000.0 + TABLE_CENTER_M[1], z_mm / 1000.0]
    )


def tasks_from_plan(plan: AssemblyPlan, blockset: BlockSet) -> tuple[list[BlockTask], list[str]]:
    """Allocate the plan, fill heights, and turn each block into a task (plan order)."""
    resolved = resolve_heights(plan)
    allocation = allocate(resolved, blockset)
    tasks: list[BlockTask] = []
    for block, alloc in zip(resolved.blocks, allocation.blocks, strict=True):
        assert block.position.z is not None
        planned = (block.position.x, block.position.y, block.position.z)
        if alloc.missing or alloc.block_type is None:
            tasks.append(BlockTask(alloc.index, block.name, None, planned))
            continue
        bt = alloc.block_type
        spec = BlockSpec(bt.shape, tuple(e / 1000.0 for e in bt.extents_mm))  # type: ignore[arg-type]
        target = pose_matrix(plan_to_world(*planned), alloc.orientation)
        tasks.append(BlockTask(alloc.index, block.name, alloc.instance, planned, spec, target))
    return tasks, list(allocation.missing_blocks)
