"""Renders of a plan in its planned colours, headless (TinyRenderer), fixed cameras.

The cameras are data: an orthographic view of the build area from a fixed direction, so
renders of different iterations are directly comparable (the Selector compares them).
"""

from __future__ import annotations

import io
import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from PIL import Image

from idfra.bullet import pybullet
from idfra.errors import InputError
from idfra.geometry import resolve_heights
from idfra.physics import StabilityWorld
from idfra.plan import AssemblyPlan
from idfra.sim.cameras import CameraView
from idfra.storage import write_bytes_atomic

RENDER_SIZE_PX = 512
RENDER_HALF_WIDTH_M = 0.2  # the window at the target: the build area with a margin
RENDER_TARGET_M = (0.0, 0.0, 0.1)
# A narrow field of view from far away is nearly orthographic, so sizes compare across
# the image (TinyRenderer clips true orthographic projections away).
RENDER_FOV_DEG = 10.0
RENDER_DISTANCE_M = RENDER_HALF_WIDTH_M / math.tan(math.radians(RENDER_FOV_DEG / 2.0))
BACKGROUND_RGB = (235, 238, 242)
# fitted renders (recognition, survey): the structure spans this share of the image
FIT_FILL = 0.8
FIT_MIN_EXTENT_M = 0.02  # a window never narrower than this (a single small block)
SEGMENT_BODY_MASK = (1 << 24) - 1  # PyBullet's segmentation: the body id is in the low 24 bits


VIEWS: dict[str, CameraView] = {
    "iso": CameraView(direction=(0.6, -1.0, 0.8), up=(0.0, 0.0, 1.0)),
    "front": CameraView(direction=(0.0, -1.0, 0.0), up=(0.0, 0.0, 1.0)),
    "side": CameraView(direction=(1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)),
    "top": CameraView(direction=(0.0, 0.0, 1.0), up=(0.0, 1.0, 0.0)),
}


@dataclass(frozen=True)
class Framing:
    """What the camera looks at (world metres) and the half width of the window there."""

    target: tuple[float, float, float] = RENDER_TARGET_M
    half_width_m: float = RENDER_HALF_WIDTH_M

    @property
    def distance_m(self) -> float:
        return self.half_width_m / math.tan(math.radians(RENDER_FOV_DEG / 2.0))


def render_world(
    world: StabilityWorld, view: str, size: int = RENDER_SIZE_PX, framing: Framing | None = None
) -> np.ndarray:
    """An RGB image (size × size × 3, uint8) of a world with visual shapes."""
    return _capture(world, view, size, framing)[0]


def _capture(
    world: StabilityWorld, view: str, size: int, framing: Framing | None
) -> tuple[np.ndarray, np.ndarray]:
    """The RGB image and the body id under each pixel (-1: background)."""
    if view not in VIEWS:
        raise InputError(f"unknown view {view!r} (choose from {', '.join(VIEWS)})")
    framing = framing or Framing()
    camera = VIEWS[view]
    direction = np.asarray(camera.direction) / np.linalg.norm(camera.direction)
    target = np.asarray(framing.target)
    distance = framing.distance_m
    eye = target + distance * direction
    view_matrix = world.client.computeViewMatrix(eye.tolist(), target.tolist(), list(camera.up))
    projection = world.client.computeProjectionMatrixFOV(
        RENDER_FOV_DEG, 1.0, distance / 4.0, distance * 2.0
    )
    _, _, rgba, _, segmentation = world.client.getCameraImage(
        size,
        size,
        viewMatrix=view_matrix,
        projectionMatrix=projection,
        renderer=pybullet.ER_TINY_RENDERER,
        lightDirection=[0.4, -0.6, 1.0],
        shadow=1,
    )
    image = np.reshape(np.asarray(rgba, dtype=np.uint8), (size, size, 4))[:, :, :3].copy()
    bodies = np.reshape(np.asarray(segmentation), (size, size)) & SEGMENT_BODY_MASK
    bodies[np.reshape(np.asarray(segmentation), (size, size)) < 0] = -1
    image[bodies < 0] = BACKGROUND_RGB
    return image, bodies


def render_plan(
    plan: AssemblyPlan, *, view: str = "iso", size: int = RENDER_SIZE_PX, settle: bool = False
) -> np.ndarray:
    """Render a plan at its planned poses, or after settling under gravity (``settle``)."""
    plan = resolve_heights(plan)
    with StabilityWorld(visual=True) as world:
        for block in plan.blocks:
            world.add(block)
        if settle:
            world.settle(stop_when_unstable=False)
        return render_world(world, view, size)


def fitted_framing(world: StabilityWorld, view: str, fill: float = FIT_FILL) -> Framing:
    """A window around the world's blocks as the camera sees them, so their extent spans
    ``fill`` of the image along its longer axis (the image is square)."""
    if not world.bodies:
        return Framing()
    corners = []
    for body in world.bodies:
        low, high = world.client.getAABB(body)
        corners += [(x, y, z) for x in (low[0], high[0]) for y in (low[1], high[1])
                    for z in (low[2], high[2])]  # fmt: skip
    points = np.asarray(corners)
    camera = VIEWS[view]
    forward = -np.asarray(camera.direction) / np.linalg.norm(camera.direction)
    right = np.cross(forward, camera.up)
    right /= np.linalg.norm(right)
    up = np.cross(right, forward)
    centre = (points.min(axis=0) + points.max(axis=0)) / 2.0
    across = (points - centre) @ right
    upward = (points - centre) @ up
    # shift the centre so the projected box is centred, then size the window to it
    centre = (
        centre + right * (across.max() + across.min()) / 2 + up * (upward.max() + upward.min()) / 2
    )
    extent = max(across.max() - across.min(), upward.max() - upward.min(), FIT_MIN_EXTENT_M)
    target = (float(centre[0]), float(centre[1]), float(centre[2]))
    return Framing(target=target, half_width_m=float(extent) / 2.0 / fill)


@dataclass(frozen=True)
class FittedRender:
    image: np.ndarray
    fill: float  # the structure's pixel extent over the image's shorter side (0..1)


def render_plan_fitted(
    plan: AssemblyPlan, *, view: str = "iso", size: int = RENDER_SIZE_PX, fill: float = FIT_FILL
) -> FittedRender:
    """The settled plan in its planned colours, the camera fitted to the structure's box."""
    plan = resolve_heights(plan)
    with StabilityWorld(visual=True) as world:
        for block in plan.blocks:
            world.add(block)
        world.settle(stop_when_unstable=False)
        image, bodies = _capture(world, view, size, fitted_framing(world, view, fill))
        blocks = np.isin(bodies, world.bodies)
    return FittedRender(image=image, fill=structure_fill(blocks))


def structure_fill(mask: np.ndarray) -> float:
    """How much of the image's shorter side the masked pixels span (the longer of their box's
    width and height)."""
    rows = np.flatnonzero(mask.any(axis=1))
    cols = np.flatnonzero(mask.any(axis=0))
    if not len(rows):
        return 0.0
    span = max(int(rows[-1] - rows[0]) + 1, int(cols[-1] - cols[0]) + 1)
    shorter = int(min(mask.shape))
    return round(span / shorter, 4)


def save_png(image: np.ndarray, path: Path) -> None:
    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG")
    write_bytes_atomic(Path(path), buffer.getvalue())
