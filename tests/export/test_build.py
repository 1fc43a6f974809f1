"""A recorded build: where its program expects the cup to meet each block (the top face
centres), and the refusals when there is no build to trust."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.config import EXPORT
from idfra.errors import SimulationError
from idfra.export.build import _top_centre, record_build
from idfra.plan import parse_plan
from idfra.sim.layout import SpawnPose
from idfra.sim.world import pose_matrix
from tests.export.test_replay import ONE_POST, PRINTED, TOWER, _cuboid

EXTENTS = (0.02, 0.04, 0.06)


@pytest.mark.parametrize(
    ("turn", "top"),
    [
        (Rotation.identity(), (0.1, 0.2, 0.33)),  # its z axis up: half its height above
        (Rotation.from_euler("x", 180, degrees=True), (0.1, 0.2, 0.33)),  # z down
        (Rotation.from_euler("y", 90, degrees=True), (0.1, 0.2, 0.31)),  # x down
        (Rotation.from_euler("y", -90, degrees=True), (0.1, 0.2, 0.31)),  # x up
        (Rotation.from_euler("x", 90, degrees=True), (0.1, 0.2, 0.32)),  # y up
        (Rotation.from_euler("x", -90, degrees=True), (0.1, 0.2, 0.32)),  # y down
        (
            Rotation.from_euler("x", 80, degrees=True),
            (0.1, 0.2 + 0.02 * np.cos(np.radians(80)), 0.3 + 0.02 * np.sin(np.radians(80))),
        ),
    ],
    ids=["z-up", "z-down", "x-down", "x-up", "y-up", "y-down", "y-nearly-up"],
)
def test_the_top_face_is_the_one_whose_axis_looks_most_up(turn: Rotation, top: tuple):
    pose = pose_matrix([0.1, 0.2, 0.3], turn.as_matrix())
    assert _top_centre(pose, EXTENTS) == pytest.approx(np.array(top), abs=1e-12)


def test_the_guarded_moves_aim_below_the_spawned_and_the_planned_top_faces():
    layout = {"25x25x50-cuboid_1": SpawnPose(0.12, -0.38, 0.3)}
    params = replace(EXPORT, guard_overshoot_m=0.02)
    program, result = record_build(ONE_POST, PRINTED, layout=layout, params=params)
    assert result.success
    [block] = program.blocks
    assert (block.index, block.name, block.instance) == (0, "post", "25x25x50-cuboid_1")
    # the post stands where the layout put it: its top face 50 mm up, then at the plan's
    assert block.pick_tip[:3, 3] == pytest.approx([0.12, -0.38, 0.05], abs=1e-4)
    assert block.place_tip[:3, 3] == pytest.approx([0.0, -0.5, 0.05], abs=1e-4)
    limits = [step.tip[:3, 3] for step in program.steps if step.kind == "guarded"]
    below = 0.02  # the given overshoot, not the default's
    assert np.array(limits) == pytest.approx(
        np.array([[0.12, -0.38, 0.05 - below], [0.0, -0.5, 0.05 - below]]), abs=1e-4
    )
    assert program.params == params


def test_a_plan_the_set_cannot_build_is_refused_naming_the_blocks():
    plan = parse_plan(
        [_cuboid("big", (33, 33, 33), 0, 0), _cuboid("bigger", (33, 33, 33), 50, 0)], source="big"
    )
    with pytest.raises(SimulationError) as caught:
        record_build(plan, PRINTED)
    assert str(caught.value) == (
        "the plan needs blocks the set lacks: 33x33x33-cuboid_1, 33x33x33-cuboid_2"
    )


def test_a_build_that_fails_gives_no_program_and_names_the_blocks_off_the_plan():
    out_of_reach = {
        "25x25x50-cuboid_1": SpawnPose(1.5, 0.0, 0.0),
        "25x25x25-cuboid_1": SpawnPose(1.5, 0.2, 0.0),
    }
    with pytest.raises(SimulationError) as caught:
        record_build(TOWER, PRINTED, layout=out_of_reach)
    assert str(caught.value) == (
        "the simulated build failed (25x25x50-cuboid_1, 25x25x25-cuboid_1 not where planned): "
        "no program"
    )
