"""Where the blocks wait before a build: a measured layout file, and the unused blocks.

A layout file gives the pose of every block the robot will pick, as measured on a real
table (plan frame: millimetres from the build-area centre on the table top, degrees)::

    {"blocks": [{"instance": "25x25x50-cuboid_1", "position": {"x": -150, "y": 120},
                 "yaw": 30}, ...]}

Each block rests upright on the table, in its block type's own orientation (its own z up),
turned by ``yaw`` about the vertical. ``instance`` is the name ``idfra check`` reports for
the plan block that uses it.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, ValidationError, field_validator

from idfra.blocks import BlockSet
from idfra.config import TABLE_CENTER_M, TABLE_HALF_EXTENT_M
from idfra.errors import InputError
from idfra.sim.tasks import BlockTask
from idfra.sim.world import BlockSpec


@dataclass(frozen=True)
class SpawnPose:
    """A block's resting pose on the table (world frame): centre x, y (m) and yaw (rad)."""

    x_m: float
    y_m: float
    yaw_rad: float


class _LayoutPosition(BaseModel):
    model_config = ConfigDict(extra="forbid")
    x: float
    y: float


class _LayoutBlock(BaseModel):
    model_config = ConfigDict(extra="forbid")
    instance: str
    position: _LayoutPosition
    yaw: float = 0.0

    @field_validator("yaw")
    @classmethod
    def _finite(cls, value: float) -> float:
        if not math.isfinite(value):
            raise ValueError("yaw must be finite")
        return value


class _Layout(BaseModel):
    model_config = ConfigDict(extra="forbid")
    blocks: list[_LayoutBlock]


def load_layout(path: str | Path) -> dict[str, SpawnPose]:
    """Read a layout file: instance name -> spawn pose (world frame)."""
    path = Path(path)
    try:
        data: Any = json.loads(path.read_text())
    except OSError as exc:
        raise InputError(f"layout {path}: cannot read it ({exc.strerror})") from None
    except json.JSONDecodeError as exc:
        raise InputError(f"layout {path}: not JSON ({exc.msg} at line {exc.lineno})") from None
    try:
        layout = _Layout.model_validate(data)
    except ValidationError as exc:
        first = exc.errors()[0]
        where = ".".join(str(p) for p in first["loc"])
        raise InputError(f"layout {path}: {where}: {first['msg']}") from None
    poses: dict[str, SpawnPose] = {}
    for block in layout.blocks:
        if block.instance in poses:
            raise InputError(f"layout {path}: {block.instance} is given twice")
        x = block.position.x / 1000.0 + TABLE_CENTER_M[0]
        y = block.position.y / 1000.0 + TABLE_CENTER_M[1]
        if max(abs(x - TABLE_CENTER_M[0]), abs(y - TABLE_CENTER_M[1])) > TABLE_HALF_EXTENT_M:
            raise InputError(f"layout {path}: {block.instance} is off the table")
        poses[block.instance] = SpawnPose(x, y, math.radians(block.yaw))
    return poses


def layout_for(tasks: list[BlockTask], poses: dict[str, SpawnPose]) -> list[SpawnPose]:
    """The pose of every present task's block, in task order."""
    out = []
    for task in tasks:
        if task.spec is None or task.instance is None:
            continue
        if task.instance not in poses:
            raise InputError(
                f"layout: no pose for {task.instance} (plan block {task.index} '{task.name}')"
            )
        out.append(poses[task.instance])
    return out


def unused_blocks(tasks: list[BlockTask], blockset: BlockSet) -> list[BlockSpec]:
    """The blocks of the set the plan does not use (the paper's table holds the whole set)."""
    used: dict[tuple[str, tuple[float, float, float]], int] = {}
    for task in tasks:
        if task.spec is not None:
            key = (task.spec.shape.value, task.spec.extents_m)
            used[key] = used.get(key, 0) + 1
    extra = []
    for block_type in blockset.types:
        spec = BlockSpec(
            block_type.shape,
            (
                block_type.extents_mm[0] / 1e3,
                block_type.extents_mm[1] / 1e3,
                block_type.extents_mm[2] / 1e3,
            ),
        )
        spare = block_type.count - used.get((spec.shape.value, spec.extents_m), 0)
        extra.extend([spec] * max(0, spare))
    return extra
