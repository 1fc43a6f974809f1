"""What the build looked like: keyframes after each placement, final views, an optional GIF.

Rendering is the expensive part of a build, so nothing is rendered unless asked: keyframes
only when recording, GIF frames (one per ``gif_frame_period_s`` of sim time, the paper's
8 fps) only with ``gif=True``. TinyRenderer, headless, no shadows.
"""

from __future__ import annotations

import time
from pathlib import Path

import numpy as np

from idfra.bullet import pybullet
from idfra.config import RECORDING, RecordingParams
from idfra.sim.cameras import DIAGONAL, FINAL_VIEWS, Camera
from idfra.sim.world import World


def render(world: World, camera: Camera) -> np.ndarray:
    """An RGB image (H, W, 3) uint8 of the world from the camera."""
    view = pybullet.computeViewMatrix(
        camera.position, camera.target, camera.up, physicsClientId=world.cid
    )
    projection = pybullet.computeProjectionMatrixFOV(
        camera.fov_deg,
        camera.width / camera.height,
        camera.near,
        camera.far,
        physicsClientId=world.cid,
    )
    _, _, rgba, _, _ = pybullet.getCameraImage(
        camera.width,
        camera.height,
        view,
        projection,
        shadow=0,
        renderer=pybullet.ER_TINY_RENDERER,
        flags=pybullet.ER_NO_SEGMENTATION_MASK,
        physicsClientId=world.cid,
    )
    image = np.asarray(rgba, dtype=np.uint8).reshape(camera.height, camera.width, 4)
    return image[:, :, :3].copy()


def save_png(image: np.ndarray, path: Path) -> Path:
    from PIL import Image

    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_suffix(path.suffix + ".tmp")
    Image.fromarray(image).save(tmp, format="PNG")
    tmp.replace(path)
    return path


class Recorder:
    """Collects keyframes, final views and GIF frames of one build, and the time they cost."""

    def __init__(
        self,
        world: World,
        out_dir: Path | None,
        *,
        gif: bool = False,
        params: RecordingParams = RECORDING,
    ) -> None:
        self.world = world
        self.out_dir = out_dir
        self.params = params
        self.keyframes: list[Path] = []
        self.views: dict[str, Path] = {}
        self.frames: list[np.ndarray] = []
        self.render_seconds = 0.0
        self.gif_path: Path | None = None
        if gif:
            every = max(1, round(params.gif_frame_period_s / world.params.dt))
            world.add_step_hook(every, self._gif_frame)

    def _render(self, camera: Camera) -> np.ndarray:
        start = time.perf_counter()
        image = render(self.world, camera)
        self.render_seconds += time.perf_counter() - start
        return image

    def _gif_frame(self, _steps: int) -> None:
        self.frames.append(self._render(DIAGONAL))

    def keyframe(self, label: str) -> Path | None:
        if self.out_dir is None:
            return None
        image = self._render(DIAGONAL)
        path = save_png(
            image, self.out_dir / "keyframes" / f"{len(self.keyframes):02d}_{label}.png"
        )
        self.keyframes.append(path)
        return path

    def final_views(self) -> dict[str, Path]:
        if self.out_dir is None:
            return {}
        for camera in FINAL_VIEWS:
            self.views[camera.name] = save_png(
                self._render(camera), self.out_dir / f"final_{camera.name}.png"
            )
        return self.views

    def write_gif(self) -> Path | None:
        if self.out_dir is None or not self.frames:
            return None
        import imageio.v2 as imageio

        path = self.out_dir / "execution.gif"
        tmp = self.out_dir / "execution.gif.tmp"
        self.out_dir.mkdir(parents=True, exist_ok=True)
        imageio.mimsave(
            tmp, self.frames, format="GIF", duration=1000.0 / self.params.gif_fps, loop=0
        )
        tmp.replace(path)
        self.gif_path = path
        return path
