"""Small builders for plans in tests."""

from __future__ import annotations

from typing import Any

from idfra.plan import AssemblyPlan, parse_plan


def cuboid(
    x: float,
    y: float,
    z: float | None,
    dims: tuple[float, float, float],
    yaw: float = 0.0,
    name: str = "block",
) -> dict[str, Any]:
    position: dict[str, float] = {"x": x, "y": y}
    if z is not None:
        position["z"] = z
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "color": [0.5, 0.5, 0.5],
        "position": position,
        "yaw": yaw,
    }


def cylinder(x: float, y: float, z: float | None, radius: float, height: float) -> dict[str, Any]:
    position: dict[str, float] = {"x": x, "y": y}
    if z is not None:
        position["z"] = z
    return {
        "name": "disc",
        "shape": "cylinder",
        "dimensions": {"radius": radius, "height": height},
        "color": [0.2, 0.4, 0.8, 1.0],
        "position": position,
        "yaw": 0,
    }


def plan(*blocks: dict[str, Any]) -> AssemblyPlan:
    return parse_plan(list(blocks), source="test")
