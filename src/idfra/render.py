"""Renders of a plan in its planned colours, headless (TinyRenderer), fixed cameras.

The cameras are data: an orthographic view of the build area from a fixed direction, so
renders of different iterations are directly comparable (the Selector compares them).
"""

from __future__ import annotations

import io
import math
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


VIEWS: dict[str, CameraView] = {
    "iso": CameraView(direction=(0.6, -1.0, 0.8), up=(0.0, 0.0, 1.0)),
    "front": CameraView(direction=(0.0, -1.0, 0.0), up=(0.0, 0.0, 1.0)),
    "side": CameraView(direction=(1.0, 0.0, 0.0), up=(0.0, 0.0, 1.0)),
    "top": CameraView(direction=(0.0, 0.0, 1.0), up=(0.0, 1.0, 0.0)),
}


def render_world(world: StabilityWorld, view: str, size: int = RENDER_SIZE_PX) -> np.ndarray:
    """An RGB image (size × size × 3, uint8) of a world with visual shapes."""
    if view not in VIEWS:
        raise InputError(f"unknown view {view!r} (choose from {', '.join(VIEWS)})")
    camera = VIEWS[view]
    direction = np.asarray(camera.direction) / np.linalg.norm(camera.direction)
    target = np.asarray(RENDER_TARGET_M)
    eye = target + RENDER_DISTANCE_M * direction
    view_matrix = world.client.computeViewMatrix(eye.tolist(), target.tolist(), list(camera.up))
    projection = world.client.computeProjectionMatrixFOV(
        RENDER_FOV_DEG, 1.0, RENDER_DISTANCE_M / 4.0, RENDER_DISTANCE_M * 2.0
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
    background = np.reshape(np.asarray(segmentation), (size, size)) < 0
    image[background] = BACKGROUND_RGB
    return image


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


def save_png(image: np.ndarray, path: Path) -> None:
    buffer = io.BytesIO()
    Image.fromarray(image).save(buffer, format="PNG")
    write_bytes_atomic(Path(path), buffer.getvalue())
