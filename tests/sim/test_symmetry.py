"""Box symmetries, cylinder yaw, and the orientation questions the build asks of them."""

from __future__ import annotations

import math

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.blocks import Shape
from idfra.inventory import yaw_matrix
from idfra.sim.symmetry import (
    box_symmetries,
    needed_vertical_axis,
    orientation_error,
    place_orientation,
    split_grasp_yaw,
    wrap_angle,
)
from idfra.sim.world import BlockSpec, pose_matrix

CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))
POST = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.05))
SLAB = BlockSpec(Shape.CUBOID, (0.09, 0.07, 0.02))
CYLINDER = BlockSpec(Shape.CYLINDER, (0.04, 0.04, 0.04))
TIP_OVER_X = Rotation.from_euler("x", 90, degrees=True).as_matrix()
DOWN_TOOL = np.diag([1.0, -1.0, -1.0])  # tool z pointing down


@pytest.mark.parametrize(("spec", "count"), [(CUBE, 24), (POST, 8), (SLAB, 4)])
def test_a_box_has_as_many_symmetries_as_equal_extents_allow(spec, count):
    assert len(box_symmetries(spec.extents_m)) == count


def test_a_half_turned_slab_has_no_orientation_error():
    half_turn = yaw_matrix(180.0)
    assert orientation_error(SLAB, half_turn, np.eye(3)) < 1e-9


def test_a_quarter_turned_slab_is_off_by_a_quarter_turn():
    assert orientation_error(SLAB, yaw_matrix(90.0), np.eye(3)) == pytest.approx(math.pi / 2)


def test_a_cylinder_ignores_yaw_but_not_tipping():
    assert orientation_error(CYLINDER, yaw_matrix(37.0), np.eye(3)) < 1e-9
    assert orientation_error(CYLINDER, TIP_OVER_X, np.eye(3)) == pytest.approx(math.pi / 2)


def test_an_upright_post_needs_no_turn_and_a_lying_one_does():
    assert needed_vertical_axis(POST, yaw_matrix(30.0), np.eye(3)) is None
    axis = needed_vertical_axis(POST, TIP_OVER_X, np.eye(3))
    assert axis is not None
    assert np.allclose(np.abs(axis), [0.0, 0.0, 1.0])


def test_an_upside_down_post_needs_no_turn():
    flipped = Rotation.from_euler("x", 180, degrees=True).as_matrix()
    assert needed_vertical_axis(POST, flipped, np.eye(3)) is None


def test_the_grasp_yaw_splits_the_yaw_change_in_two():
    # the slab must turn +40°: the cup takes it at -20° (relative to the block), so the
    # wrist turns 20° before the pick and 20° after
    assert split_grasp_yaw(SLAB, np.eye(3), yaw_matrix(40.0)) == pytest.approx(math.radians(-20.0))
    assert split_grasp_yaw(CYLINDER, np.eye(3), yaw_matrix(40.0)) == 0.0


def test_the_place_orientation_keeps_the_tool_down_and_turns_the_wrist_least():
    grip = pose_matrix((0.0, 0.0, 0.0125), DOWN_TOOL.T)  # block frame in the tool frame
    rot = place_orientation(SLAB, yaw_matrix(170.0), DOWN_TOOL, grip)
    assert rot is not None
    # 170° and -10° look the same for a slab; -10° needs the smaller wrist turn
    assert orientation_error(SLAB, rot, yaw_matrix(170.0)) < 1e-9
    assert abs(math.atan2(rot[1, 0], rot[0, 0])) == pytest.approx(math.radians(10.0))


def test_a_block_held_on_its_side_has_no_place_orientation():
    sideways = pose_matrix((0.0, 0.0, 0.0125), TIP_OVER_X)
    assert place_orientation(SLAB, np.eye(3), DOWN_TOOL, sideways) is None


@pytest.mark.parametrize(
    ("angle", "wrapped"), [(3 * math.pi / 2, -math.pi / 2), (-math.pi, -math.pi), (0.5, 0.5)]
)
def test_angles_wrap_into_minus_pi_to_pi(angle, wrapped):
    assert wrap_angle(angle) == pytest.approx(wrapped)
