"""Blocks as a plan places them: a block type in an orientation (``Part``), and the turns used."""

from __future__ import annotations

from dataclasses import dataclass

from idfra.blocks import BlockType, Shape


@dataclass(frozen=True)
class Part:
    """A block type in the orientation a plan asks for (``dims`` = extents x, y, z)."""

    type: BlockType
    dims: tuple[float, float, float]

    @property
    def shape(self) -> Shape:
        return self.type.shape

    @property
    def dx(self) -> float:
        return self.dims[0]

    @property
    def dy(self) -> float:
        return self.dims[1]

    @property
    def dz(self) -> float:
        return self.dims[2]

    @property
    def reoriented(self) -> bool:
        return abs(self.dims[2] - self.type.extents_mm[2]) > 1e-6

    def turned(self) -> Part:
        """The same block turned 90° about z (no re-orientation for the robot)."""
        return Part(self.type, (self.dims[1], self.dims[0], self.dims[2]))


def native(t: BlockType) -> Part:
    return Part(t, t.extents_mm)


def long_x(t: BlockType) -> Part:
    """Upright as it comes, its longer horizontal side along x."""
    x, y, z = t.extents_mm
    return Part(t, (max(x, y), min(x, y), z))


def long_y(t: BlockType) -> Part:
    x, y, z = t.extents_mm
    return Part(t, (min(x, y), max(x, y), z))


def laid_long_x(t: BlockType) -> Part:
    """A cuboid laid down on its largest face, its longest side along x (re-orientation)."""
    a, b, c = sorted(t.extents_mm, reverse=True)
    return Part(t, (a, b, c))
