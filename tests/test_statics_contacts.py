"""The statics' rigid blocks and contacts with exact values: masses and frames in SI units,
where each contact's points lie and which way it pushes (no LP where none is needed)."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from idfra import statics
from idfra.config import PHYSICS
from idfra.errors import SimulationError
from idfra.statics import (
    GROUND_BODY,
    EquilibriumResult,
    check_equilibrium,
    cone_edges,
    contact_prefix_equilibria,
    plan_contacts,
    plan_frames,
    prefix_equilibria,
    solve_equilibrium,
)
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)


def side_contacts(*blocks: dict) -> list[tuple[int, int, list[float], list[list[float]]]]:
    """(body, other, normal, points in mm) of every contact between two blocks."""
    _, contacts = plan_contacts(plan(*blocks))
    return [
        (c.body, c.other, c.normal.round(6).tolist(), (c.points_m * 1000).round(6).tolist())
        for c in contacts
        if c.other != GROUND_BODY
    ]


def test_rigid_blocks_are_in_kilograms_and_metres_sized_by_their_longest_side():
    frames = plan_frames(
        plan(
            cuboid(10, -20, 15, (40, 20, 30)),
            cuboid(-5, 30, 45, (20, 40, 30)),
            cuboid(0, 0, 80, (20, 30, 40)),
            cylinder(60, 0, 10, 10, 20),
        )
    )
    masses = [b.mass_kg for b in frames.blocks]
    density = PHYSICS.density_kg_m3
    cubic = density * 0.04 * 0.02 * 0.03
    assert masses == pytest.approx([cubic, cubic, cubic, density * np.pi * 0.01**2 * 0.02])
    assert [b.size_m for b in frames.blocks] == pytest.approx([0.04, 0.04, 0.04, 0.02])
    assert frames.blocks[0].com_m.tolist() == pytest.approx([0.01, -0.02, 0.015])
    assert frames.bottoms.tolist() == [0.0, 30.0, 60.0, 0.0]
    assert frames.tops.tolist() == [30.0, 60.0, 100.0, 20.0]
    assert frames.centres.tolist() == [[10, -20], [-5, 30], [0, 0], [60, 0]]
    assert frames.curved == [False, False, False, True]
    assert frames.friction == 0.25


def test_a_block_without_a_height_is_refused_by_name():
    with pytest.raises(SimulationError, match=r"^block 'block' has no height: resolve heights"):
        plan_frames(plan(cuboid(0, 0, None, CUBE)))


def test_a_block_on_the_table_is_pushed_up_at_its_footprints_corners():
    _, contacts = plan_contacts(plan(cuboid(10, 0, 12.5, CUBE)))
    (ground,) = contacts
    assert (ground.body, ground.other, ground.friction) == (0, GROUND_BODY, 0.25)
    assert ground.normal.tolist() == [0.0, 0.0, 1.0]
    corners = sorted(map(tuple, (ground.points_m * 1000).round(6).tolist()))
    assert corners == [(-2.5, -12.5, 0), (-2.5, 12.5, 0), (22.5, -12.5, 0), (22.5, 12.5, 0)]


def test_the_table_supports_a_bottom_up_to_the_contact_tolerance_above_it():
    assert len(plan_contacts(plan(cuboid(0, 0, 14.5, CUBE)))[1]) == 1  # 2 mm up
    assert plan_contacts(plan(cuboid(0, 0, 14.6, CUBE)))[1] == []


def test_a_support_within_the_tolerance_acts_midway_between_the_two_faces():
    # the upper bottom 2 mm above the lower top: pushed up at z = 26 mm
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 39.5, CUBE)) == [
        (1, 0, [0.0, 0.0, 1.0], [[12.5, -12.5, 26], [-12.5, -12.5, 26], [-12.5, 12.5, 26],
                                 [12.5, 12.5, 26]]),
    ]  # fmt: skip
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 39.6, CUBE)) == []


def test_footprints_overlapping_by_1_mm2_are_an_edge_touch_not_a_support():
    # corner on corner, one on the other: neither a support nor a side contact
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(24, 24, 37.5, CUBE)) == []
    # the same corners side by side: they push through the sides they share
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(24, 24, 12.5, CUBE)) == [
        (0, 1, [-1.0, 0.0, 0.0], [[12, 13, 0], [12, 13, 25], [12, 11, 0], [12, 11, 25]]),
    ]


def test_side_faces_push_apart_along_their_shared_rectangle():
    # x = 12.5, y over the face and the tolerance, from the bottom to the lower top
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(25, 0, 12.5, CUBE)) == [
        (0, 1, [-1.0, 0.0, 0.0], [[12.5, 13, 0], [12.5, 13, 25], [12.5, -13, 0], [12.5, -13, 25]]),
    ]
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(0, 25, 22.5, (25, 25, 45))) == [
        (0, 1, [0.0, -1.0, 0.0], [[13, 12.5, 0], [13, 12.5, 25], [-13, 12.5, 0], [-13, 12.5, 25]]),
    ]


def test_turned_side_faces_push_along_their_common_normal():
    c, s = np.cos(np.pi / 6), np.sin(np.pi / 6)
    ((body, other, normal, points),) = side_contacts(
        cuboid(0, 0, 12.5, CUBE, yaw=30), cuboid(25 * c, 25 * s, 12.5, CUBE, yaw=30)
    )
    assert (body, other) == (0, 1)
    assert normal == pytest.approx([-c, -s, 0.0])
    # the segment along the shared face, its ends at the bottom and the lower top
    assert np.asarray(points) == pytest.approx(
        np.array(
            [[17.32532, -5.00833, 0], [17.32532, -5.00833, 25],
             [4.32532, 17.50833, 0], [4.32532, 17.50833, 25]]
        ),
        abs=1e-5,
    )  # fmt: skip


def test_a_cylinder_touches_a_side_face_along_one_vertical_line():
    # the cylinder's polygon reaches 0.3 µm short of its radius
    ((body, other, normal, points),) = side_contacts(
        cylinder(0, 0, 10, 10, 20), cuboid(22.5, 0, 12.5, CUBE)
    )
    assert (body, other, normal) == (0, 1, [-1.0, 0.0, 0.0])
    assert np.asarray(points) == pytest.approx(
        np.array([[9.9997, 0, 0], [9.9997, 0, 20]]), abs=1e-5
    )


def test_sides_a_sliver_apart_touch_within_the_tolerance():
    # 0.97 mm apart: the two 0.5 mm margins overlap by a 0.03 mm sliver (under 1 mm²)
    ((body, other, normal, points),) = side_contacts(
        cuboid(0, 0, 12.5, CUBE), cuboid(25.97, 0, 12.5, CUBE)
    )
    assert (body, other, normal) == (0, 1, [-1.0, 0.0, 0.0])
    assert [p[0] for p in points] == pytest.approx([12.985] * 4)
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(26.1, 0, 12.5, CUBE)) == []


def test_a_thin_plate_is_pushed_away_from_its_neighbour():
    # the plate's centre is 0.75 mm from the shared face, on either side of it
    assert side_contacts(cuboid(0, 0, 12.5, (1.5, 25, 25)), cuboid(-13.25, 0, 12.5, CUBE)) == [
        (0, 1, [1.0, 0.0, 0.0], [[-0.75, 13, 0], [-0.75, 13, 25], [-0.75, -13, 0],
                                 [-0.75, -13, 25]]),
    ]  # fmt: skip
    assert side_contacts(cuboid(0, 0, 12.5, (1.5, 25, 25)), cuboid(13.25, 0, 12.5, CUBE)) == [
        (0, 1, [-1.0, 0.0, 0.0], [[0.75, 13, 0], [0.75, 13, 25], [0.75, -13, 0], [0.75, -13, 25]]),
    ]


def test_sides_that_share_no_more_than_the_tolerance_in_height_do_not_touch():
    # one cube on the table, the other raised: 1 mm, 2 mm and 2.1 mm of shared height
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(25, 0, 36.5, CUBE)) == []
    assert side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(25, 0, 35.5, CUBE)) == []
    ((_, _, _, points),) = side_contacts(cuboid(0, 0, 12.5, CUBE), cuboid(25, 0, 35.4, CUBE))
    assert sorted({p[2] for p in points}) == pytest.approx([22.9, 25.0])


def test_no_blocks_are_in_equilibrium():
    assert solve_equilibrium([], []) == EquilibriumResult(True, [], [])


def test_the_plans_gravity_and_friction_are_the_ones_checked():
    resting = plan(cuboid(0, 0, 12.5, CUBE))
    upwards = replace(PHYSICS, gravity=9.81)  # nothing holds a block down to the table
    assert check_equilibrium(resting).equilibrium
    assert check_equilibrium(resting, upwards).unbalanced == [0]
    assert [r.equilibrium for r in prefix_equilibria(resting, upwards)] == [False]
    lean = plan(
        cuboid(0, 0, 12.5, CUBE), cuboid(40, 0, 25, (25, 25, 50)), cuboid(15, 0, 37.5, CUBE)
    )
    slippery = replace(PHYSICS, lateral_friction=0.2)
    assert [r.equilibrium for r in prefix_equilibria(lean)] == [True, True, True]
    assert [r.equilibrium for r in prefix_equilibria(lean, slippery)] == [True, True, False]


def test_the_friction_pyramid_starts_across_x_and_turns_about_the_normal():
    # normal z: the first edge leans along z × x = +y, then a third of a turn each
    edges = cone_edges(np.array([0.0, 0.0, 1.0]), 0.5, 3)
    h = 0.5 * np.sqrt(3) / 2
    assert edges == pytest.approx(np.array([[0, 0.5, 1], [-h, -0.25, 1], [h, -0.25, 1]]))
    # a normal off every axis: the first edge leans along n × x
    diagonal = cone_edges(np.array([1.0, 1.0, 1.0]) / np.sqrt(3), 0.5, 3)
    a, b, c = 0.57735, 0.930904, 0.223797
    assert diagonal == pytest.approx(np.array([[a, b, c], [c, a, b], [b, c, a]]), abs=1e-6)
    # a normal 0.9 along x: n × y instead (x would be too close to the normal)
    near_x = cone_edges(np.array([0.9, 0.3, np.sqrt(0.1)]), 0.5, 3)
    assert near_x == pytest.approx(
        np.array(
            [[0.734252, 0.3, 0.787956], [1.105433, -0.113068, 0.123426],
             [0.860316, 0.713068, 0.037301]]
        ),
        abs=1e-6,
    )  # fmt: skip


def test_residuals_are_the_missing_force_over_the_weight_and_moment_over_weight_times_size():
    # nothing holds a block in the air: all of its weight is missing
    air = plan(cuboid(0, 0, 40, CUBE))
    assert check_equilibrium(air) == EquilibriumResult(False, [0], [1.0])
    assert prefix_equilibria(air) == [EquilibriumResult(False, [0], [1.0])]
    # a 25 mm cube 0.2 mm past its support's edge: a moment of 0.2 mm of its weight
    over = check_equilibrium(plan(cuboid(0, 0, 12.5, CUBE), cuboid(12.7, 0, 37.5, CUBE)))
    assert over.unbalanced == [1]
    assert over.residuals == pytest.approx([0.0, 0.008], abs=1e-9)
    cantilever = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, (50, 25, 25)),
    )
    assert check_equilibrium(cantilever).residuals == pytest.approx([0.0, 0.0625, 0.0], abs=1e-9)


def test_large_problems_assembled_sparse_give_the_dense_verdicts(monkeypatch):
    monkeypatch.setattr(statics, "DENSE_LP_ENTRIES", 0)
    assert check_equilibrium(plan(cuboid(0, 0, 40, CUBE))).residuals == [1.0]
    over = check_equilibrium(plan(cuboid(0, 0, 12.5, CUBE), cuboid(12.7, 0, 37.5, CUBE)))
    assert over.residuals == pytest.approx([0.0, 0.008], abs=1e-9)
    # blocks of different masses: the counterweight holds the beam only once both are on
    blocks = plan(
        cuboid(0, 0, 25, (25, 25, 50)),
        cuboid(30, 0, 62.5, (100, 25, 25)),
        cuboid(-10, 0, 87.5, (50, 25, 25)),
        cuboid(-10, 0, 112.5, (50, 25, 25)),
    )
    assert [r.equilibrium for r in prefix_equilibria(blocks)] == [True, False, False, True]


def test_a_thin_tile_rests_on_the_table_and_on_nothing_else():
    _, contacts = plan_contacts(plan(cuboid(0, 0, 1, (25, 25, 2))))
    assert [(c.body, c.other) for c in contacts] == [(0, GROUND_BODY)]
    assert check_equilibrium(plan(cuboid(0, 0, 1, (25, 25, 2)))).equilibrium


def test_prefixes_a_proof_showed_standing_are_reported_so_without_an_lp():
    blocks, contacts = plan_contacts(plan(cuboid(0, 0, 40, CUBE), cuboid(0, 0, 80, CUBE)))
    # nothing holds these two blocks: only the LP says so
    assert contact_prefix_equilibria(blocks, contacts, PHYSICS.gravity, [True, True]) == [
        EquilibriumResult(True, [], [0.0]),
        EquilibriumResult(True, [], [0.0, 0.0]),
    ]
    assert contact_prefix_equilibria(blocks, contacts, PHYSICS.gravity, [True, False]) == [
        EquilibriumResult(True, [], [0.0]),
        EquilibriumResult(False, [0, 1], [1.0, 1.0]),
    ]
    assert contact_prefix_equilibria(blocks, contacts, PHYSICS.gravity) == [
        EquilibriumResult(False, [0], [1.0]),
        EquilibriumResult(False, [0, 1], [1.0, 1.0]),
    ]
    # a prefix shown to tip is reported so, with no LP (no residuals, no block named)
    assert contact_prefix_equilibria(
        blocks, contacts, PHYSICS.gravity, [False, False], tips=[True, False]
    ) == [
        EquilibriumResult(False, [], []),
        EquilibriumResult(False, [0, 1], [1.0, 1.0]),
    ]
