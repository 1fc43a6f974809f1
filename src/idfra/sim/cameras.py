"""Cameras as data: where they stand, where they look, how wide, how many pixels.

The diagonal camera is the paper's GIF camera (reference §4.9): 240 × 240 at
(0.25, −0.8, 0.2), 90° vertical field of view, looking 30° down towards the build area (its
optical axis meets the table at (0.077, −0.5)). Front and side views frame the build area.
A ``CameraView`` is the direction-only camera of the plan renders (``idfra.render``).
"""

from __future__ import annotations

from dataclasses import dataclass

from idfra.config import RECORDING, TABLE_CENTER_M


@dataclass(frozen=True)
class Camera:
    name: str
    width: int
    height: int
    fov_deg: float  # vertical
    position: tuple[float, float, float]
    target: tuple[float, float, float]
    up: tuple[float, float, float] = (0.0, 0.0, 1.0)
    near: float = 0.01
    far: float = 10.0


@dataclass(frozen=True)
class CameraView:
    """Where an orthographic camera of a plan render looks from (a direction from the
    target) and its up; the render sizes and frames the view itself."""

    direction: tuple[float, float, float]
    up: tuple[float, float, float]


_CX, _CY = TABLE_CENTER_M
DIAGONAL = Camera(
    "diagonal",
    RECORDING.keyframe_size_px,
    RECORDING.keyframe_size_px,
    90.0,
    (0.25, -0.8, 0.2),
    (0.077, -0.5, 0.0),
)
FRONT = Camera(
    "front",
    RECORDING.view_size_px,
    RECORDING.view_size_px,
    40.0,
    (_CX, _CY - 0.75, 0.2),
    (_CX, _CY, 0.06),
)
SIDE = Camera(
    "side",
    RECORDING.view_size_px,
    RECORDING.view_size_px,
    40.0,
    (_CX + 0.75, _CY, 0.2),
    (_CX, _CY, 0.06),
)
FINAL_VIEWS = (DIAGONAL, FRONT, SIDE)
