"""Small block sets for the offline designer's module tests."""

from __future__ import annotations

from idfra.blocks import BlockSet, parse_blockset


def cuboids(**types: tuple[float, float, float, int]) -> BlockSet:
    """A block set of cuboid types: ``name=(x, y, z, count)`` in mm."""
    return parse_blockset(
        {
            name: {
                "shape": "cuboid",
                "dimensions": {"x": x, "y": y, "z": z},
                "number_available": count,
            }
            for name, (x, y, z, count) in types.items()
        },
        name="test",
        source="test",
    )
