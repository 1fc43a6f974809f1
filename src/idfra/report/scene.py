"""A plan as the 3-D viewer draws it: one box or cylinder per block, in millimetres."""

from __future__ import annotations

from typing import Any

from idfra.blocks import Shape
from idfra.check import CheckReport
from idfra.geometry import resolve_heights
from idfra.plan import AssemblyPlan


def scene_blocks(plan: AssemblyPlan, check: CheckReport | None) -> list[dict[str, Any]]:
    """The viewer's blocks: shape, centre (plan frame, mm), extents, yaw, colour, missing.

    A block is missing when the inventory could not give it a real block (its check entry
    has no instance); the viewer draws those as red wireframes.
    """
    missing = {b.index for b in check.blocks if b.instance is None} if check else set()
    blocks = []
    for index, block in enumerate(resolve_heights(plan).blocks):
        x, y, z = block.extents_mm
        blocks.append(
            {
                "name": block.name,
                "shape": "cylinder" if block.shape is Shape.CYLINDER else "cuboid",
                "center": [block.position.x, block.position.y, block.position.z or z / 2],
                "size": [x, y, z],
                "yaw": block.yaw,
                "color": [round(c, 4) for c in block.color[:3]],
                "missing": index in missing,
            }
        )
    return blocks
