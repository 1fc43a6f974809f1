"""Recording: the table laid in from a cached background gives the plain render; the GIF."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from idfra.blocks import Shape
from idfra.inventory import yaw_matrix
from idfra.sim.cameras import FINAL_VIEWS
from idfra.sim.recording import Recorder, _camera_image, render
from idfra.sim.robot import UR5e
from idfra.sim.world import BlockSpec, World


def test_composited_render_matches_a_plain_render():
    with World() as world:
        UR5e(world)
        spec = BlockSpec(Shape.CUBOID, (0.05, 0.025, 0.025))
        world.add_block(spec, (0.02, -0.5, 0.0125), yaw_matrix(23.0))
        world.add_block(
            BlockSpec(Shape.CYLINDER, (0.04, 0.04, 0.04)), (-0.05, -0.6, 0.02), np.eye(3)
        )
        plains = []
        for camera in FINAL_VIEWS:
            plain, _ = _camera_image(world.cid, camera, mask=False)
            plains.append(plain)
            fast = render(world, camera)
            assert fast.shape == (camera.height, camera.width, 3)
            assert np.mean(np.any(fast != plain, axis=2)) < 1e-3
        # the table is visible again afterwards: a plain render is the one from before
        again, _ = _camera_image(world.cid, FINAL_VIEWS[0], mask=False)
        assert np.array_equal(again, plains[0])


def test_gif_frames_at_the_papers_rate(tmp_path: Path):
    from PIL import Image

    with World() as world:
        UR5e(world)
        world.add_block(BlockSpec(Shape.CUBOID, (0.025,) * 3), (0.0, -0.5, 0.3), np.eye(3))
        recorder = Recorder(world, tmp_path, gif=True)
        world.step(round(1.0 / world.params.dt))  # 1 s of a falling block: 8 frames
        path = recorder.write_gif()
    assert path is not None and path.is_file()
    assert len(recorder.frames) == 8
    with Image.open(path) as gif:
        assert gif.size == (240, 240)
        assert gif.n_frames >= 2


def test_the_arm_is_hidden_in_the_front_and_side_final_views(tmp_path: Path):
    from PIL import Image

    with World() as world:
        robot = UR5e(world)
        world.add_block(BlockSpec(Shape.CUBOID, (0.025,) * 3), (0.0, -0.5, 0.0125), np.eye(3))
        Recorder(world, tmp_path, robot=robot.body).final()
        with World() as bare:  # the same scene without an arm
            bare.add_block(BlockSpec(Shape.CUBOID, (0.025,) * 3), (0.0, -0.5, 0.0125), np.eye(3))
            for camera in FINAL_VIEWS:
                shown = np.asarray(Image.open(tmp_path / f"final_{camera.name}.png").convert("RGB"))
                without_arm = render(bare, camera)
                differs = np.mean(np.any(shown != without_arm, axis=2))
                if camera.name == "diagonal":
                    assert differs > 0.01  # the paper's camera keeps the arm in view
                else:
                    assert differs < 1e-3
