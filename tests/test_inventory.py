import itertools

import numpy as np
import pytest
from hypothesis import given
from hypothesis import strategies as st

from idfra.blocks import load_blockset, parse_blockset
from idfra.inventory import allocate, realising_rotation, rotations_deg
from tests.plans import cuboid, cylinder, plan


def block_set(types):
    return parse_blockset(types, name="t", source="t")


ODD = block_set(
    {"odd": {"dimensions": {"x": 90, "y": 70, "z": 20}, "shape": "cuboid", "number_available": 6}}
)


@pytest.mark.parametrize("requested", list(itertools.permutations((90, 70, 20))))
def test_every_permutation_is_realised_by_a_rotation(requested):
    allocation = allocate(plan(cuboid(0, 0, 10, requested)), ODD)
    block = allocation.blocks[0]
    assert not block.missing
    rotated = np.abs(block.base_rotation) @ np.array([90, 70, 20])
    assert np.allclose(rotated, requested)
    assert np.isclose(np.linalg.det(block.base_rotation), 1.0)
    assert block.needs_reorientation == (requested[2] != 20)


def test_native_orientation_needs_no_rotation():
    block = allocate(plan(cuboid(0, 0, 10, (90, 70, 20), yaw=30)), ODD).blocks[0]
    assert np.allclose(block.base_rotation, np.eye(3))
    assert block.rotation_deg == pytest.approx((0, 0, 30))


def test_swap_of_horizontal_axes_is_a_yaw_not_a_flip():
    block = allocate(plan(cuboid(0, 0, 10, (70, 90, 20))), ODD).blocks[0]
    assert not block.needs_reorientation
    assert abs(block.rotation_deg[2]) == pytest.approx(90)


def test_laying_down_is_one_quarter_turn():
    giraffe = load_blockset("giraffe")
    block = allocate(plan(cuboid(0, 0, 12.5, (50, 25, 25))), giraffe).blocks[0]
    assert block.instance == "25x25x50-cuboid_1"
    angle = np.degrees(np.arccos((np.trace(block.base_rotation) - 1) / 2))
    assert angle == pytest.approx(90)


def test_seventh_cube_is_reported_missing():
    giraffe = load_blockset("giraffe")
    cubes = [cuboid(30 * i - 90, 0, 12.5, (25, 25, 25)) for i in range(7)]
    allocation = allocate(plan(*cubes), giraffe)
    assert allocation.missing_blocks == ["25x25x25-cuboid_7"]
    assert [b.instance for b in allocation.blocks][:2] == ["25x25x25-cuboid_1", "25x25x25-cuboid_2"]


def test_unknown_size_keeps_requested_dimensions():
    allocation = allocate(plan(cuboid(0, 0, 5, (33, 33, 10))), load_blockset("giraffe"))
    assert allocation.missing_blocks == ["33x33x10-cuboid_1"]


def test_float_tolerance_and_uses_share_a_counter():
    shark = load_blockset("shark")
    allocation = allocate(
        plan(cuboid(0, 0, 25, (25.0, 25.2, 49.7)), cuboid(40, 0, 12.5, (50, 25, 25))), shark
    )
    assert [b.instance for b in allocation.blocks] == ["25x25x50-cuboid_1", "25x25x50-cuboid_2"]
    assert not allocation.blocks[0].needs_reorientation
    outside = allocate(plan(cuboid(0, 0, 25, (25.0, 25.0, 50.6))), shark)
    assert outside.missing_blocks == ["25x25x50.6-cuboid_1"]


def test_cylinder_matches_only_upright_and_by_shape():
    burger = load_blockset("burger")
    allocation = allocate(plan(cylinder(0, 0, 5, 30, 10), cuboid(0, 0, 15, (60, 60, 10))), burger)
    assert allocation.blocks[0].instance == "60x60x10-cylinder_1"
    assert allocation.missing_blocks == ["60x60x10-cuboid_1"]


dims = st.tuples(*[st.integers(min_value=5, max_value=120)] * 3)


@given(dims, st.permutations([0, 1, 2]))
def test_realising_rotation_exists_for_any_permutation(own, order):
    requested = tuple(own[i] for i in order)
    rotation = realising_rotation(own, requested)
    assert rotation is not None
    assert np.allclose(np.abs(rotation) @ np.array(own), requested)


def test_the_axis_rotations_are_the_24_proper_ones_smallest_turn_first():
    from idfra.inventory import _axis_rotations

    rotations = _axis_rotations()
    assert len(rotations) == 24
    assert len({tuple(r.flatten()) for r in rotations}) == 24
    for rotation in rotations:
        assert np.allclose(rotation @ rotation.T, np.eye(3))
        assert np.isclose(np.linalg.det(rotation), 1.0)
        assert set(np.abs(rotation).sum(axis=0)) == {1.0}
    assert np.array_equal(rotations[0], np.eye(3))
    angles = [np.degrees(np.arccos(np.clip((np.trace(r) - 1) / 2, -1, 1))) for r in rotations]
    assert angles == sorted(angles)
    assert np.allclose(angles[1:7], 90) and np.allclose(angles[7:15], 120)
    # among the quarter turns, the two that keep z up (turns about z) come first
    assert [r[2, 2] for r in rotations[1:3]] == [1.0, 1.0]
    assert all(r[2, 2] != 1.0 for r in rotations[3:7])


def test_an_extent_off_by_exactly_the_tolerance_still_matches():
    from idfra.config import DIM_MATCH_TOL_MM

    assert realising_rotation((25, 25, 50), (25 + DIM_MATCH_TOL_MM, 25, 50)) is not None
    assert realising_rotation((25, 25, 50), (25 + 2 * DIM_MATCH_TOL_MM, 25, 50)) is None
    burger = load_blockset("burger")
    edge = cylinder(0, 0, 5, 30 + DIM_MATCH_TOL_MM / 2, 10 - DIM_MATCH_TOL_MM)
    assert allocate(plan(edge), burger).missing_blocks == []


def test_unknown_sizes_are_counted_per_size_and_the_plan_goes_on_after_them():
    giraffe = load_blockset("giraffe")
    blocks = [
        cuboid(0, 0, 5, (33, 33, 10), yaw=15),
        cuboid(50, 0, 5, (33, 33, 10)),
        cuboid(-50, 0, 12.5, (25, 25, 25), yaw=90),
    ]
    allocation = allocate(plan(*blocks), giraffe)
    assert [b.index for b in allocation.blocks] == [0, 1, 2]
    assert [b.instance for b in allocation.blocks] == [
        "33x33x10-cuboid_1",
        "33x33x10-cuboid_2",
        "25x25x25-cuboid_1",
    ]
    assert [b.missing for b in allocation.blocks] == [True, True, False]
    assert allocation.missing_blocks == ["33x33x10-cuboid_1", "33x33x10-cuboid_2"]
    assert [b.index for b in allocation.placed] == [2]
    unknown, _, cube = allocation.blocks
    assert unknown.block_type is None and cube.block_type is giraffe.types[0]
    # a missing block still has its planned turn, for renders and reports
    assert unknown.rotation_deg == pytest.approx((0, 0, 15))
    assert unknown.quaternion_xyzw == pytest.approx(
        (0, 0, np.sin(np.radians(7.5)), np.cos(np.radians(7.5)))
    )
    assert cube.quaternion_xyzw == pytest.approx((0, 0, np.sqrt(0.5), np.sqrt(0.5)))


def test_uses_beyond_the_count_are_marked_missing_block_by_block():
    giraffe = load_blockset("giraffe")
    cubes = [cuboid(30 * i - 90, 0, 12.5, (25, 25, 25)) for i in range(7)]
    flags = [b.missing for b in allocate(plan(*cubes), giraffe).blocks]
    assert flags == [False] * 6 + [True]


@pytest.mark.parametrize(
    ("yaw", "expected"),
    [(1.0, 1.0), (12.3456789, 12.345679), (-0.0, 0.0), (-90.0, -90.0)],
)
def test_euler_angles_are_rounded_to_a_millionth_of_a_degree_without_negative_zero(yaw, expected):
    block = allocate(plan(cuboid(0, 0, 10, (90, 70, 20), yaw=yaw)), ODD).blocks[0]
    roll, pitch, turned = block.rotation_deg
    assert turned == expected
    assert np.copysign(1.0, roll) == np.copysign(1.0, pitch) == 1.0  # 0.0, never -0.0
    assert np.copysign(1.0, turned) == np.copysign(1.0, expected)


def test_a_yawed_cylinder_is_upright_and_turned_about_z():
    burger = load_blockset("burger")
    block = allocate(plan(cylinder(0, 0, 5, 30, 10)), burger).blocks[0]
    assert np.array_equal(block.base_rotation, np.eye(3))
    assert np.allclose(block.orientation, np.eye(3))
    assert not block.needs_reorientation


def test_the_angles_of_every_block_come_in_one_conversion_in_plan_order():
    giraffe = load_blockset("giraffe")
    blocks = allocate(
        plan(
            cuboid(0, 0, 12.5, (25, 25, 50), yaw=30),  # standing: a turn about z
            cuboid(60, 0, 12.5, (50, 25, 25)),  # laid down: a quarter turn about y
            cuboid(-60, 0, 12.5, (25, 50, 25), yaw=-45),  # laid down the other way, turned
        ),
        giraffe,
    ).blocks
    angles = rotations_deg(blocks)
    assert angles == [b.rotation_deg for b in blocks]
    assert angles[0] == (0.0, 0.0, 30.0)
    assert [abs(a) for a in angles[1]] == [0.0, 90.0, 0.0]
    assert abs(angles[2][0]) == 90.0 and angles[2][1] == 0.0
    assert rotations_deg([]) == []


def test_blocks_turned_about_z_alone_get_the_angles_of_the_full_conversion():
    from scipy.spatial.transform import Rotation

    yaws = [0.0, 30.0, -45.0, 89.9999996, 90.0, 179.9999999, 180.0, -180.0, 271.3, -359.5]
    giraffe = load_blockset("giraffe")
    standing = [cuboid(40 * i, 0, 25, (25, 25, 50), yaw=y) for i, y in enumerate(yaws)]
    blocks = allocate(plan(*standing), giraffe).blocks
    stacked = np.stack([b.orientation for b in blocks])
    full = Rotation.from_matrix(stacked).as_euler("xyz", degrees=True)
    expected = [tuple(0.0 if round(a, 6) == 0 else round(a, 6) for a in row) for row in full]
    assert rotations_deg(blocks) == expected
    assert [a[2] for a in expected] == [
        0.0,
        30.0,
        -45.0,
        90.0,
        90.0,
        180.0,
        180.0,
        -180.0,
        -88.7,
        0.5,
    ]
