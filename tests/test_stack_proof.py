import math
from dataclasses import replace

import numpy as np
import pytest

from idfra.config import PHYSICS
from idfra.stack_proof import plan_statics, prefix_statics, prove_stack
from idfra.statics import prefix_equilibria
from tests.plans import cuboid, cylinder, plan

POST = (25, 25, 50)
CUBE = (25, 25, 25)


def test_a_cube_on_a_post_is_proven_with_its_distance_to_the_edge():
    # the cube's centre 5 mm out: 7.5 mm from the post's edge; the post carries both,
    # their centre of mass 5/3 mm out, 10.83 mm inside the post's footprint on the table
    proof = prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(5, 0, 62.5, CUBE)))
    assert proof.margins_mm == [pytest.approx(12.5), pytest.approx(7.5)]
    assert proof.least_margin_mm == pytest.approx(7.5)
    assert proof.all_proven


def test_the_carried_weight_counts_on_the_lower_joint():
    # two cubes each 8 mm further out: the top one alone is 4.5 mm inside the middle, but the
    # middle carries it, their centre of mass 12 mm out: 0.5 mm inside the bottom's edge
    proof = prove_stack(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(8, 0, 37.5, CUBE), cuboid(16, 0, 62.5, CUBE))
    )
    assert proof.margins_mm[2] == pytest.approx(0.5)
    assert proof.margins_mm[1] == pytest.approx(4.5)


def test_a_block_past_its_edge_is_not_proven():
    proof = prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(13, 0, 62.5, CUBE)))
    assert proof.margins_mm[0] == pytest.approx(12.5)
    assert proof.margins_mm[1] is None
    assert not proof.all_proven and proof.least_margin_mm is None


def test_a_block_built_before_its_support_is_proven_only_once_the_support_is_there():
    proof = prove_stack(plan(cuboid(0, 0, 62.5, CUBE), cuboid(0, 0, 25, POST)))
    assert proof.margins_mm[0] is None
    assert proof.margins_mm[1] == pytest.approx(12.5)


def test_bridges_and_side_contacts_are_left_to_the_lp():
    # the two posts stand alone first (12.5 mm inside their footprints); the beam on both
    # makes the third prefix a bridge
    bridge = plan(
        cuboid(-30, 0, 25, POST), cuboid(30, 0, 25, POST), cuboid(0, 0, 62.5, (100, 25, 25))
    )
    assert prove_stack(bridge).margins_mm == [pytest.approx(12.5), pytest.approx(12.5), None]
    side_by_side = plan(cuboid(0, 0, 12.5, CUBE), cuboid(25, 0, 12.5, CUBE))
    assert prove_stack(side_by_side).margins_mm == [pytest.approx(12.5), None]


def test_a_block_is_proven_on_its_one_support_until_a_later_block_supports_it_too():
    # a cube 17 mm out on its post tips (4.5 mm past the edge); the post placed after it
    # carries it too: a bridge, left to the LP, as is the prefix with the falling cube
    blocks = plan(
        cuboid(0, 0, 12.5, CUBE),
        cuboid(36, 0, 12.5, CUBE),
        cuboid(0, 0, 37.5, CUBE),
        cuboid(53, 0, 37.5, CUBE),
        cuboid(72, 0, 12.5, CUBE),
    )
    proof = prove_stack(blocks)
    assert proof.margins_mm[:3] == [pytest.approx(12.5), pytest.approx(12.5), pytest.approx(12.5)]
    assert proof.margins_mm[3:] == [None, None]
    statics, _ = prefix_statics(blocks)
    assert [p.equilibrium for p in statics] == [True, True, True, False, True]
    assert [p.equilibrium for p in prefix_equilibria(blocks)] == [True, True, True, False, True]


def test_a_cylinder_is_measured_against_its_disc_and_what_it_stands_on():
    # on the table: the disc's polygon, its inscribed radius 20 cos(pi / 64); on a cube 3 mm
    # off centre: the cube's whole top lies under the disc, 9.5 mm from the near edge
    alone = prove_stack(plan(cylinder(3, 0, 20, 20, 40)))
    assert alone.margins_mm[0] == pytest.approx(19.976, abs=1e-3)
    on_cube = prove_stack(plan(cuboid(0, 0, 12.5, CUBE), cylinder(3, 0, 45, 20, 40)))
    assert on_cube.margins_mm[1] == pytest.approx(9.5)


@pytest.mark.parametrize("offset", [0.0, 6.0, 12.0, 12.4, 12.6, 13.0, 20.0])
def test_the_proof_and_the_lp_give_the_same_verdicts(offset):
    blocks = plan(
        cuboid(0, 0, 25, POST),
        cuboid(offset, 0, 62.5, CUBE),
        cuboid(offset / 2, 0, 87.5, CUBE),
    )
    lp = [p.equilibrium for p in prefix_equilibria(blocks)]
    statics, proof = prefix_statics(blocks)
    assert [p.equilibrium for p in statics] == lp
    assert proof.all_proven == all(lp)


@pytest.mark.parametrize(
    ("out_mm", "tips"), [(-1.0, False), (0.005, False), (0.02, True), (4.5, True)]
)
def test_a_stack_whose_carried_centre_is_outside_its_support_is_shown_to_tip(out_mm, tips):
    # the cube's centre out_mm past the post's edge: beyond STACK_TIP_MM it tips, and the
    # LP agrees; within it (or inside the edge) the proof says nothing of tipping
    blocks = plan(cuboid(0, 0, 25, POST), cuboid(12.5 + out_mm, 0, 62.5, CUBE))
    proof = prove_stack(blocks)
    assert proof.tips == [False, tips]
    lp = prefix_equilibria(blocks)
    assert lp[1].equilibrium is (out_mm < 0)
    assert (proof.margins_mm[1] is not None) is (out_mm < 0)


def test_side_contacts_and_bridges_are_never_shown_to_tip():
    lean = plan(
        cuboid(0, 0, 12.5, CUBE), cuboid(45, 0, 20, (25, 25, 40)), cuboid(20, 0, 37.5, CUBE)
    )
    bridge = plan(
        cuboid(-30, 0, 25, POST), cuboid(30, 0, 25, POST), cuboid(20, 0, 62.5, (100, 25, 25))
    )
    assert prove_stack(lean).tips == [False, False, False]
    assert prove_stack(bridge).tips == [False, False, False]


def test_a_cube_held_only_by_a_walls_side_is_left_to_the_lp():
    # its one contact is the wall's face (a line in plan): not a support the proof can use
    hung = plan(cuboid(25, 0, 60, CUBE), cuboid(0, 0, 50, (25, 25, 100)))
    proof = prove_stack(hung)
    assert proof.margins_mm == [None, None] and proof.tips == [False, False]


@pytest.mark.parametrize("centre", [(15.0, 12.5), (12.5, 15.0)])
def test_a_centre_in_line_with_an_edge_beyond_a_corner_is_its_distance_from_the_corner(centre):
    # the cube's overlap with the post is a 10 x 12.5 mm quarter; its centre lies on the line
    # of one of its edges, 2.5 mm beyond the corner: outside by 2.5 mm, so the stack tips
    x, y = centre
    proof = prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(x, y, 62.5, CUBE)))
    assert proof.margins_mm == [pytest.approx(12.5), None]
    assert proof.tips == [False, True]


def test_a_triangular_contact_holds_a_centre_inside_it():
    from idfra.stack_proof import _convex_hull, _hull_margin_mm

    hull = _convex_hull(np.array([[0.0, 0.0], [0.0, 0.03], [0.03, 0.0]]))
    assert hull.tolist() == [[0.0, 0.0], [0.03, 0.0], [0.0, 0.03]]  # counter-clockwise
    # inside: 5 mm from both legs (14.1 mm from the long side); outside: 10 mm from a corner
    assert _hull_margin_mm(hull, np.array([0.005, 0.005])) == pytest.approx(5.0)
    assert _hull_margin_mm(hull, np.array([0.04, 0.0])) == pytest.approx(-10.0)


def test_a_line_or_a_point_of_contact_holds_no_centre_even_on_it():
    from idfra.stack_proof import _hull_margin_mm

    line = [[0.0, 0.0], [0.02, 0.0]]
    assert _hull_margin_mm(line, np.array([0.01, 0.003])) == pytest.approx(-3.0)
    assert _hull_margin_mm(line, np.array([0.01, 0.0])) == 0.0
    assert _hull_margin_mm(line, np.array([0.025, 0.0])) == pytest.approx(-5.0)  # past its end
    assert _hull_margin_mm([[0.01, 0.01]], np.array([0.01, 0.014])) == pytest.approx(-4.0)
    assert _hull_margin_mm([], np.array([0.0, 0.0])) == -float("inf")


def test_the_lp_prefixes_take_the_plans_friction():
    # the top cube overhangs its post by 3 mm into a wall beside it: the wall's push and the
    # post's friction hold it while 3 / 25 < μ (0.25 here), not with μ = 0.09
    held = plan(
        cuboid(0, 0, 25, POST), cuboid(40.5, 0, 37.5, (25, 25, 75)), cuboid(15.5, 0, 62.5, CUBE)
    )
    slippery = replace(PHYSICS, lateral_friction=0.3)
    assert [p.equilibrium for p in plan_statics(held).prefixes] == [True, True, True]
    assert [p.equilibrium for p in plan_statics(held, slippery).prefixes] == [True, True, False]
    prefixes, _ = prefix_statics(held, slippery)
    assert [p.equilibrium for p in prefixes] == [True, True, False]


def test_an_empty_plan_has_no_prefixes():
    found = plan_statics(plan())
    assert found.prefixes == [] and found.proof.margins_mm == [] and found.proof.tips == []


def test_a_whole_stack_shown_to_tip_can_be_left_to_the_caller_to_solve():
    # the top cube 4.5 mm past the middle one's edge: only the whole stack tips
    stack = plan(cuboid(0, 0, 25, POST), cuboid(0, 0, 62.5, CUBE), cuboid(17, 0, 87.5, CUBE))
    assert prove_stack(stack).tips == [False, False, True]
    solved = plan_statics(stack)
    assert solved.prefixes[-1].equilibrium is False and solved.prefixes[-1].unbalanced == [2]
    left = plan_statics(stack, solve_tipping_whole=False)
    assert [p.equilibrium for p in left.prefixes] == [True, True, False]
    assert left.prefixes[-1].unbalanced == []  # shown to tip: no LP named anything
    whole = left.solve_whole()
    assert whole.equilibrium is False and whole.unbalanced == [2]
    assert whole.residuals == solved.prefixes[-1].residuals


def test_the_signed_margin_says_how_far_outside_a_stack_tips_and_tips_by_compares_it():
    # the cube 17 mm out on its post: its centre 4.5 mm past the post's edge
    proof = prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(17, 0, 62.5, CUBE)))
    assert proof.signed_mm == [pytest.approx(12.5), pytest.approx(-4.5)]
    assert proof.tips_by(4.0) == [False, True]
    assert proof.tips_by(5.0) == [False, False]  # not that far outside
    bridge = plan(
        cuboid(-30, 0, 25, POST), cuboid(30, 0, 25, POST), cuboid(0, 0, 62.5, (100, 25, 25))
    )
    assert prove_stack(bridge).signed_mm == [pytest.approx(12.5), pytest.approx(12.5), None]


def test_a_stack_off_the_origin_is_measured_from_its_own_edges():
    # a post at (30, 20) mm: the cube 3, 5 mm off its centre lies 7.5 mm inside its far y
    # edge (9.5 from x's); 15, 16 mm off, beyond its corner by (2.5, 3.5) mm
    inside = prove_stack(plan(cuboid(30, 20, 25, POST), cuboid(33, 25, 62.5, CUBE)))
    assert inside.signed_mm == [pytest.approx(12.5), pytest.approx(7.5)]
    beyond = prove_stack(plan(cuboid(30, 20, 25, POST), cuboid(45, 36, 62.5, CUBE)))
    assert beyond.signed_mm[1] == pytest.approx(-math.hypot(2.5, 3.5))
    assert beyond.tips == [False, True]


def test_a_prefix_tips_by_a_distance_only_past_it():
    proof = prove_stack(plan(cuboid(0, 0, 25, POST), cuboid(13.5, 0, 62.5, CUBE)))
    past = proof.signed_mm[1]
    assert past == pytest.approx(-1.0)
    assert proof.tips_by(-past) == [False, False]
    assert proof.tips_by(-past - 1e-9) == [False, True]
