"""What the build looked like: keyframes after each placement, final views, an optional GIF.

Rendering is the expensive part of a build, so nothing is rendered unless asked: keyframes
only when recording, GIF frames (one per ``gif_frame_period_s`` of sim time, the paper's
8 fps) only with ``gif=True``. TinyRenderer, headless, no shadows.

TinyRenderer's cost is mostly the pixels it fills, and the table fills most of every view
(~70 % of a 240 × 240 frame's time). So the table is rendered once per camera and process,
alone (``_background``), and each frame renders the world with the table hidden and lays
what it drew (segmentation mask ≥ 0) over that background: the same image, as nothing in
the scene is below the table top. View and projection matrices are computed once per
camera. GIF frames share one palette (median cut of a few frames) applied through a 32³
lookup table, instead of quantising every frame on its own.
"""

from __future__ import annotations

import contextlib
import functools
import io
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np

from idfra.bullet import pybullet
from idfra.config import RECORDING, TABLE_RGBA, RecordingParams
from idfra.outcome import Keyframe, KeyframeKind
from idfra.render import save_png
from idfra.sim.cameras import DIAGONAL, FINAL_VIEWS, Camera
from idfra.sim.world import World
from idfra.storage import write_bytes_atomic


@functools.lru_cache(maxsize=16)
def _matrices(camera: Camera) -> tuple[tuple[float, ...], tuple[float, ...]]:
    view = pybullet.computeViewMatrix(camera.position, camera.target, camera.up)
    projection = pybullet.computeProjectionMatrixFOV(
        camera.fov_deg, camera.width / camera.height, camera.near, camera.far
    )
    return tuple(view), tuple(projection)


def _camera_image(cid: int, camera: Camera, *, mask: bool) -> tuple[np.ndarray, np.ndarray | None]:
    view, projection = _matrices(camera)
    _, _, rgba, _, seg = pybullet.getCameraImage(
        camera.width,
        camera.height,
        view,
        projection,
        shadow=0,
        renderer=pybullet.ER_TINY_RENDERER,
        flags=0 if mask else pybullet.ER_NO_SEGMENTATION_MASK,
        physicsClientId=cid,
    )
    shape = (camera.height, camera.width)
    image = np.asarray(rgba, dtype=np.uint8).reshape(*shape, 4)[:, :, :3]
    return image, (np.asarray(seg).reshape(shape) if mask else None)


@functools.lru_cache(maxsize=16)
def _background(camera: Camera) -> np.ndarray:
    """The empty table from ``camera`` (rendered in a world of its own, once per process)."""
    with World() as empty:
        image, _ = _camera_image(empty.cid, camera, mask=False)
    image = image.copy()
    image.setflags(write=False)
    return image


def render(world: World, camera: Camera) -> np.ndarray:
    """An RGB image (H, W, 3) uint8 of the world from the camera."""
    background = _background(camera)
    cid = world.cid
    pybullet.changeVisualShape(world.table, -1, rgbaColor=(1.0, 1.0, 1.0, 0.0), physicsClientId=cid)
    try:
        image, seg = _camera_image(cid, camera, mask=True)
    finally:
        pybullet.changeVisualShape(world.table, -1, rgbaColor=TABLE_RGBA, physicsClientId=cid)
    assert seg is not None
    out = background.copy()
    np.copyto(out, image, where=(seg >= 0)[:, :, None])
    return out


def _palette(frames: list[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """One 256-colour palette for all frames, and its 32³ lookup table (5 bits a channel)."""
    from PIL import Image

    picks = [frames[i] for i in np.linspace(0, len(frames) - 1, min(8, len(frames))).astype(int)]
    sample = Image.fromarray(np.concatenate(picks, axis=0))
    quantised = sample.quantize(256, method=Image.Quantize.MEDIANCUT, dither=Image.Dither.NONE)
    raw = quantised.getpalette() or []
    palette = np.asarray(raw[: 3 * 256], dtype=np.int32).reshape(-1, 3)
    levels = (np.arange(32) * 8 + 4).astype(np.float32)
    grid = np.stack(np.meshgrid(levels, levels, levels, indexing="ij"), axis=-1).reshape(-1, 3)
    colours = palette.astype(np.float32)
    # nearest palette colour of every bin: |g - c|² = |g|² - 2 g·c + |c|², |g|² is common
    distance = (colours**2).sum(axis=1)[None, :] - 2.0 * (grid @ colours.T)
    lut = np.argmin(distance, axis=1).astype(np.uint8)
    return palette.astype(np.uint8), lut.reshape(32, 32, 32)


@contextlib.contextmanager
def _hidden(cid: int, body: int | None) -> Iterator[None]:
    """Make a body invisible to the cameras for a while (alpha 0), then restore its colours."""
    if body is None:
        yield
        return
    shapes = pybullet.getVisualShapeData(body, physicsClientId=cid)
    for shape in shapes:
        r, g, b, _ = shape[7]
        pybullet.changeVisualShape(body, shape[1], rgbaColor=(r, g, b, 0.0), physicsClientId=cid)
    try:
        yield
    finally:
        for shape in shapes:
            pybullet.changeVisualShape(body, shape[1], rgbaColor=shape[7], physicsClientId=cid)


class Recorder:
    """Collects keyframes, final views and GIF frames of one build, and the time they cost."""

    def __init__(
        self,
        world: World,
        out_dir: Path | None,
        *,
        gif: bool = False,
        params: RecordingParams = RECORDING,
        robot: int | None = None,
    ) -> None:
        """Args:
        robot: the arm's body; hidden in the front and side final views, where its parked
            wrist would stand behind the structure and read as more blocks.
        """
        self.world = world
        self.robot = robot
        self.out_dir = out_dir
        self.params = params
        self.keyframes: list[Keyframe] = []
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

    def keyframe(
        self,
        label: str,
        image: np.ndarray | None = None,
        *,
        kind: KeyframeKind = "placement",
        block_index: int | None = None,
    ) -> Keyframe | None:
        """Save a diagonal keyframe (``image`` if it was just rendered from ``DIAGONAL``).

        Args:
            kind: what it shows (a placement of plan block ``block_index``, or the final frame).
        """
        if self.out_dir is None:
            return None
        path = self.out_dir / "keyframes" / f"{len(self.keyframes):02d}_{label}.png"
        frame = Keyframe(path=path, kind=kind, block_index=block_index)
        save_png(self._render(DIAGONAL) if image is None else image, path)
        self.keyframes.append(frame)
        return frame

    def final(self) -> dict[str, Path]:
        """The ``final`` keyframe and the final views (the diagonal rendered once for both)."""
        if self.out_dir is None:
            return {}
        for camera in FINAL_VIEWS:
            if camera == DIAGONAL:
                image = self._render(camera)  # the paper's camera sees the arm too
            else:
                with _hidden(self.world.cid, self.robot):
                    image = self._render(camera)
            if camera == DIAGONAL:
                self.keyframe("final", image, kind="final")
            path = self.out_dir / f"final_{camera.name}.png"
            save_png(image, path)
            self.views[camera.name] = path
        return self.views

    def write_gif(self) -> Path | None:
        if self.out_dir is None or not self.frames:
            return None
        from PIL import Image

        path = self.out_dir / "execution.gif"
        start = time.perf_counter()
        palette, lut = _palette(self.frames)
        images = []
        for frame in self.frames:
            shifted = frame >> 3
            image = Image.fromarray(lut[shifted[:, :, 0], shifted[:, :, 1], shifted[:, :, 2]], "P")
            image.putpalette(palette.tobytes())
            images.append(image)
        buffer = io.BytesIO()
        images[0].save(
            buffer,
            format="GIF",
            save_all=True,
            append_images=images[1:],
            duration=round(1000.0 / self.params.gif_fps),
            loop=0,
            optimize=False,
        )
        write_bytes_atomic(path, buffer.getvalue())
        self.render_seconds += time.perf_counter() - start
        self.gif_path = path
        return path
