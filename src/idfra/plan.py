"""The plan file format (DESIGN §6): what to build, block by block, in build order.

A plan is a JSON list (or ``{"target": ..., "blocks": [...]}``) of
``{name, shape, dimensions, color, position {x, y, z?}, yaw}``; millimetres and degrees,
``position`` is the block centre in the plan frame (origin on the table top, +z up).
Lenient where harmless (RGB gains alpha 1, lists for dimensions and positions, ints or
floats, z optional), strict where it matters (numbers within physical bounds, known shapes).
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

from idfra.blocks import Shape
from idfra.config import (
    MAX_BLOCK_DIMENSION_MM,
    MAX_PLAN_BLOCKS,
    MAX_POSITION_MM,
    MIN_BLOCK_DIMENSION_MM,
)
from idfra.errors import PlanError, shown
from idfra.jsonfile import read_json_file


def _finite(value: float, what: str) -> float:
    if not math.isfinite(value):
        raise ValueError(f"{what} must be a finite number, got {value!r}")
    return value


def _not_boolean(value: Any, what: str) -> Any:
    """JSON ``true`` is not the number 1 here (pydantic would take it as one)."""
    if isinstance(value, bool):
        raise ValueError(f"{what} must be a number, got {str(value).lower()}")
    return value


_DIMENSION_FIELD: Any = Field(
    default=None,
    description=(
        f"millimetres, from {MIN_BLOCK_DIMENSION_MM:g} (the smallest block a cup can hold "
        f"and the statics can solve) to {MAX_BLOCK_DIMENSION_MM:g}"
    ),
    json_schema_extra={"minimum": MIN_BLOCK_DIMENSION_MM, "maximum": MAX_BLOCK_DIMENSION_MM},
)


class Dimensions(BaseModel):
    """A block's extents as the plan asks for them (after its yaw, before nothing else).

    Cuboids give ``x, y, z``; cylinders ``radius, height`` (always upright).
    """

    model_config = ConfigDict(extra="ignore")

    x: float | None = _DIMENSION_FIELD
    y: float | None = _DIMENSION_FIELD
    z: float | None = _DIMENSION_FIELD
    radius: float | None = _DIMENSION_FIELD
    height: float | None = _DIMENSION_FIELD

    @field_validator("x", "y", "z", "radius", "height", mode="before")
    @classmethod
    def _number(cls, value: Any) -> Any:
        return _not_boolean(value, "a dimension")

    @field_validator("x", "y", "z", "radius", "height")
    @classmethod
    def _positive(cls, value: float | None) -> float | None:
        if value is None:
            return None
        _finite(value, "a dimension")
        if not MIN_BLOCK_DIMENSION_MM <= value <= MAX_BLOCK_DIMENSION_MM:
            raise ValueError(
                f"a dimension must be at least {MIN_BLOCK_DIMENSION_MM:g} mm and at most "
                f"{MAX_BLOCK_DIMENSION_MM:g} mm, got {value!r}"
            )
        return value


class Position(BaseModel):
    model_config = ConfigDict(extra="ignore")

    x: float
    y: float
    z: float | None = None

    @field_validator("x", "y", "z", mode="before")
    @classmethod
    def _number(cls, value: Any) -> Any:
        return _not_boolean(value, "a coordinate")

    @field_validator("x", "y", "z")
    @classmethod
    def _bounded_coord(cls, value: float | None) -> float | None:
        if value is None:
            return None
        _finite(value, "a coordinate")
        if abs(value) > MAX_POSITION_MM:
            raise ValueError(f"a coordinate must lie within ±{MAX_POSITION_MM:g} mm, got {value!r}")
        return value

    @model_validator(mode="before")
    @classmethod
    def _from_list(cls, value: Any) -> Any:
        if isinstance(value, list | tuple):
            if len(value) not in (2, 3):
                raise ValueError(f"a position list needs 2 or 3 numbers, got {len(value)}")
            return dict(zip(("x", "y", "z"), value, strict=False))
        return value


class PlacedBlock(BaseModel):
    """One block of a plan: what it is, where its centre goes, how it is turned."""

    model_config = ConfigDict(extra="ignore")

    name: str = ""
    shape: Shape
    dimensions: Dimensions
    color: tuple[float, float, float, float] = (0.6, 0.6, 0.6, 1.0)
    position: Position
    yaw: float = 0.0

    @model_validator(mode="before")
    @classmethod
    def _lenient_fields(cls, value: Any) -> Any:
        if not isinstance(value, dict):
            return value
        data = dict(value)
        if not data.get("name") and data.get("gpt_name"):
            data["name"] = data["gpt_name"]
        if isinstance(data.get("shape"), str):
            data["shape"] = data["shape"].strip().lower()
        dims = data.get("dimensions")
        if isinstance(dims, list | tuple):
            if len(dims) == 3:
                data["dimensions"] = dict(zip(("x", "y", "z"), dims, strict=True))
            elif len(dims) == 2:
                data["dimensions"] = {"radius": dims[0], "height": dims[1]}
        if "yaw" not in data and "yaw_angle" in data:
            data["yaw"] = data["yaw_angle"]
        if data.get("yaw") is None:
            data["yaw"] = 0.0
        return data

    @field_validator("color", mode="before")
    @classmethod
    def _rgba(cls, value: Any) -> Any:
        if value is None:
            return (0.6, 0.6, 0.6, 1.0)
        if not isinstance(value, list | tuple) or len(value) not in (3, 4):
            raise ValueError("color must be [r, g, b] or [r, g, b, a]")
        if any(isinstance(v, bool) or not isinstance(v, int | float) for v in value):
            raise ValueError("color components must be numbers")
        numbers = [float(v) for v in value]
        if any(not math.isfinite(v) or v < 0 for v in numbers):
            raise ValueError("color components must be finite and non-negative")
        if any(v > 255.0 for v in numbers):
            raise ValueError("color components must lie in 0..1 (or 0..255)")
        if any(v > 1.0 for v in numbers[:3]):  # 0..255 colours, a common slip
            numbers[:3] = [v / 255.0 for v in numbers[:3]]
            if len(numbers) == 4 and numbers[3] > 1.0:
                numbers[3] /= 255.0
        if len(numbers) == 3:
            numbers.append(1.0)
        return tuple(min(v, 1.0) for v in numbers)

    @field_validator("yaw", mode="before")
    @classmethod
    def _yaw_number(cls, value: Any) -> Any:
        return _not_boolean(value, "yaw")

    @field_validator("yaw")
    @classmethod
    def _finite_yaw(cls, value: float) -> float:
        _finite(value, "yaw")
        # many turns are the same yaw; reducing them keeps radians and rotations finite
        return math.fmod(value, 360.0) if abs(value) > 360.0 else value

    @model_validator(mode="after")
    def _dimensions_fit_shape(self) -> PlacedBlock:
        d = self.dimensions
        if self.shape is Shape.CYLINDER:
            if d.radius is None or d.height is None:
                raise ValueError("a cylinder needs dimensions {radius, height}")
        elif d.x is None or d.y is None or d.z is None:
            raise ValueError("a cuboid needs dimensions {x, y, z}")
        return self

    @property
    def extents_mm(self) -> tuple[float, float, float]:
        """Requested x, y, z extents in the block's yawed frame (a cylinder is (2r, 2r, h))."""
        d = self.dimensions
        if self.shape is Shape.CYLINDER:
            assert d.radius is not None and d.height is not None
            return (2 * d.radius, 2 * d.radius, d.height)
        assert d.x is not None and d.y is not None and d.z is not None
        return (d.x, d.y, d.z)

    def to_json(self) -> dict[str, Any]:
        """The block in the plan file format (dimensions as the shape writes them)."""
        d = self.dimensions
        dims: dict[str, float | None]
        if self.shape is Shape.CYLINDER:
            dims = {"radius": d.radius, "height": d.height}
        else:
            dims = {"x": d.x, "y": d.y, "z": d.z}
        position: dict[str, float] = {"x": self.position.x, "y": self.position.y}
        if self.position.z is not None:
            position["z"] = self.position.z
        return {
            "name": self.name,
            "shape": self.shape.value,
            "dimensions": dims,
            "color": list(self.color),
            "position": position,
            "yaw": self.yaw,
        }

    def with_z(self, z: float) -> PlacedBlock:
        return self.model_copy(update={"position": self.position.model_copy(update={"z": z})})


class AssemblyPlan(BaseModel):
    """An ordered list of blocks; the order is the build order."""

    target: str | None = None
    blocks: list[PlacedBlock] = Field(default_factory=list)

    def to_json(self) -> dict[str, Any]:
        return {"target": self.target, "blocks": [b.to_json() for b in self.blocks]}

    def save(self, path: Path) -> None:
        from idfra.storage import write_json_atomic

        write_json_atomic(path, self.to_json())


def _field_path(loc: tuple[int | str, ...]) -> str:
    parts = [str(p) for p in loc if not str(p).startswith("function-")]
    # the only whole-block check is that the dimensions fit the shape
    return ".".join(parts) if parts else "dimensions"


def parse_plan(data: Any, *, source: str) -> AssemblyPlan:
    """Validate a decoded plan; errors name the source, the block index and the field."""
    target = None
    items: Any = data
    if isinstance(data, dict):
        if "blocks" not in data:
            raise PlanError(f"{source}: a plan object needs a 'blocks' list")
        items = data["blocks"]
        raw_target = data.get("target")
        target = str(raw_target) if raw_target is not None else None
    if not isinstance(items, list):
        raise PlanError(f"{source}: a plan must be a list of blocks or {{'blocks': [...]}}")
    if len(items) > MAX_PLAN_BLOCKS:
        raise PlanError(
            f"{source}: a plan may have at most {MAX_PLAN_BLOCKS} blocks, got {len(items)}"
        )
    blocks: list[PlacedBlock] = []
    for index, item in enumerate(items):
        if not isinstance(item, dict):
            raise PlanError(f"{source}: block {index}: expected an object, got {shown(item)}")
        try:
            blocks.append(PlacedBlock.model_validate(item))
        except ValidationError as exc:
            err = exc.errors()[0]
            field = _field_path(tuple(err["loc"]))
            message = err["msg"].removeprefix("Value error, ")
            raise PlanError(f"{source}: block {index}: field '{field}': {message}") from None
    return AssemblyPlan(target=target, blocks=blocks)


def load_plan(path: str | Path) -> AssemblyPlan:
    """Read and validate a plan file (NaN and Infinity are rejected per field)."""
    file = Path(path)
    return parse_plan(read_json_file(file, error=PlanError), source=str(file))


def plan_json_schema() -> dict[str, Any]:
    return AssemblyPlan.model_json_schema()
