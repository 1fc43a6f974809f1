"""Cameras are data: the paper's diagonal GIF camera and views framing the build area."""

from __future__ import annotations

import numpy as np

from idfra.config import RECORDING, TABLE_CENTER_M
from idfra.sim.cameras import DIAGONAL, FINAL_VIEWS, FRONT, SIDE


def _axis_meets_table(position: tuple[float, ...], target: tuple[float, ...]) -> np.ndarray:
    p, t = np.asarray(position), np.asarray(target)
    direction = t - p
    return p + direction * (-p[2] / direction[2])


def test_the_diagonal_camera_is_the_papers_gif_camera() -> None:
    assert (DIAGONAL.width, DIAGONAL.height) == (240, 240) == (RECORDING.keyframe_size_px,) * 2
    assert DIAGONAL.fov_deg == 90.0 and DIAGONAL.position == (0.25, -0.8, 0.2)
    hit = _axis_meets_table(DIAGONAL.position, DIAGONAL.target)
    assert np.allclose(hit[:2], (0.077, -0.5), atol=1e-9)
    down = np.degrees(
        np.arctan2(DIAGONAL.position[2], np.linalg.norm(hit[:2] - DIAGONAL.position[:2]))
    )
    assert abs(down - 30.0) < 1.0


def test_front_and_side_look_at_the_build_area_from_perpendicular_directions() -> None:
    centre = np.asarray(TABLE_CENTER_M)
    for camera in (FRONT, SIDE):
        assert np.allclose(camera.target[:2], centre)
    front = np.asarray(FRONT.position[:2]) - centre
    side = np.asarray(SIDE.position[:2]) - centre
    assert abs(float(front @ side)) < 1e-9
    assert front[1] < 0 and side[0] > 0  # in front of the table, and to its right


def test_final_views_are_named_uniquely() -> None:
    names = [camera.name for camera in FINAL_VIEWS]
    assert names == ["diagonal", "front", "side"]
