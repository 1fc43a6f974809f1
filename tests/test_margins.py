"""Tilt and placement margins against their closed forms (rigid blocks, PHYSICS μ = 0.25)."""

import math
from dataclasses import replace

import pytest

import idfra.margins as margins_module
from idfra.config import NO_EQUILIBRIUM_TILT_DEG, PHYSICS, PLACEMENT_MARGIN_CAP_MM
from idfra.geometry import resolve_heights
from idfra.margins import PlacementMargin, placement_margins, tilt_margins
from idfra.statics import prefix_equilibria
from tests.plans import cuboid, plan

MU = PHYSICS.lateral_friction**2  # block–ground and block–block: 0.25
CUBE = (25, 25, 25)


def _standing(blocks):
    return [r.equilibrium for r in prefix_equilibria(blocks)]


def _tilt(*blocks, **options):
    resolved = resolve_heights(plan(*blocks))
    return tilt_margins(resolved, _standing(resolved), **options)


def _deg(load_factor: float) -> float:
    return math.degrees(math.atan(load_factor))


def test_tall_block_on_the_table_tips_at_atan_base_over_height():
    # tipping about an edge with the centre of mass at h/2: tan θ = (b/2)/(h/2) = b/h
    (margin,) = _tilt(cuboid(0, 0, None, (25, 25, 150)))
    assert margin.degrees == pytest.approx(_deg(25 / 150), abs=1e-6)
    assert margin.direction_deg in {0.0, 90.0, 180.0, 270.0}


def test_slab_tips_across_its_narrow_side_first():
    (margin,) = _tilt(cuboid(0, 0, None, (50, 25, 150)))
    assert margin.degrees == pytest.approx(_deg(25 / 150), abs=1e-6)
    assert margin.direction_deg in {90.0, 270.0}  # across the 25 mm side, not the 50 mm
    (turned,) = _tilt(cuboid(0, 0, None, (50, 25, 150), yaw=90))
    assert turned.degrees == pytest.approx(_deg(25 / 150), abs=1e-6)
    assert turned.direction_deg in {0.0, 180.0}


@pytest.mark.parametrize(
    ("facets", "friction"),
    [(4, MU * math.cos(math.pi / 4)), (8, MU * math.cos(math.pi / 8)), (16, MU)],
)
def test_squat_block_slides_at_atan_mu_of_the_inscribed_cone(facets, friction):
    # b/h = 1 > μ: sliding governs. The pyramid's edges lie on the 16 tilt directions only
    # when it has 16 of them; with fewer, the worst direction lies between two edges, where
    # the inscribed pyramid keeps cos(π/facets) of μ.
    (margin,) = _tilt(cuboid(0, 0, None, CUBE), facets=facets)
    assert margin.degrees == pytest.approx(_deg(friction), abs=1e-6)


def test_tall_block_on_a_block_tips_at_its_centre_of_mass_distance_to_the_edge():
    # the top (25 x 25 x 100, 10 mm past the base's centre) tips about the base's edge:
    # tan θ = (12.5 - 10) / 50
    base, top = _tilt(cuboid(0, 0, None, CUBE), cuboid(10, 0, None, (25, 25, 100)))
    assert base.degrees == pytest.approx(_deg(MU * math.cos(math.pi / 8)), abs=1e-6)
    assert top.degrees == pytest.approx(_deg(2.5 / 50), abs=1e-6)
    assert top.direction_deg == 0.0


def test_whole_stack_tips_off_the_table_before_its_top_tips_off_the_base():
    # top 5 mm past centre: alone it would hold to tan θ = 7.5 / 50 = 0.15, but the pair
    # (masses 1 : 4, centre of mass at x = 4, z = 62.5) tips about the base's edge first
    _, pair = _tilt(cuboid(0, 0, None, CUBE), cuboid(5, 0, None, (25, 25, 100)))
    assert pair.degrees == pytest.approx(_deg((12.5 - 4) / 62.5), abs=1e-6)
    assert pair.direction_deg == 0.0


def test_a_plan_out_of_equilibrium_has_the_negated_tilt_that_would_restore_it():
    # the top cube's centre is 0.5 mm past the edge; a tilt towards -x of tan θ = 0.5/12.5
    # brings its resultant back onto the edge
    base, top = _tilt(cuboid(0, 0, None, CUBE), cuboid(13, 0, None, CUBE))
    assert base.degrees > 0
    assert top.degrees == pytest.approx(-_deg(0.5 / 12.5), abs=1e-6)
    assert top.direction_deg == 180.0


def test_a_floating_block_has_no_tilt_that_holds_it():
    _, floating = _tilt(cuboid(0, 0, 12.5, CUBE), cuboid(80, 0, 60, CUBE))
    assert floating.degrees == NO_EQUILIBRIUM_TILT_DEG and floating.direction_deg is None


def _placement(*blocks, **options):
    resolved = resolve_heights(plan(*blocks))
    return placement_margins(resolved, _standing(resolved), **options)


def test_placement_margin_is_the_distance_from_the_centre_of_mass_to_the_edge():
    # top cube at (3.05, 0.05) on a centred base: +x reaches the edge after 9.45 mm; the
    # bisection's grid is 0.1 mm from 0, so the last standing probe is 9.4
    base, top = _placement(cuboid(0, 0, None, CUBE), cuboid(3.05, 0.05, None, CUBE))
    assert base == PlacementMargin(PLACEMENT_MARGIN_CAP_MM, None)  # the table holds anywhere
    assert top == PlacementMargin(9.4, 0.0)


def test_placement_margin_of_a_tall_top_counts_its_centre_not_its_corners():
    _, top = _placement(cuboid(0, 0, None, CUBE), cuboid(10.05, 0, None, (25, 25, 100)))
    assert top == PlacementMargin(2.4, 0.0)  # 2.45 mm to the edge, 2.4 on the grid


def test_a_neighbour_in_the_way_blocks_that_direction():
    # a wall 1.2 mm beside the top cube's +x face (not touching: no friction from it): the
    # top cannot be misplaced into it, so the worst direction becomes +y (12.45 mm to the
    # base's edge)
    base = cuboid(0, 0, None, CUBE)
    top = cuboid(3.05, 0.05, None, CUBE)
    wall = cuboid(3.05 + 12.5 + 1.2 + 12.5, 0, None, (25, 25, 50))
    margins = _placement(base, wall, top)
    assert margins[2] == PlacementMargin(12.4, 90.0)


def test_blocks_of_a_prefix_out_of_equilibrium_have_no_margin():
    margins = _placement(cuboid(0, 0, None, CUBE), cuboid(13, 0, None, CUBE))
    assert margins[1] == PlacementMargin(0.0, None)


def test_placement_margin_resolution_and_cap_are_the_callers():
    _, top = _placement(
        cuboid(0, 0, None, CUBE), cuboid(3.05, 0.05, None, CUBE), cap_mm=8.0, resolution_mm=1.0
    )
    assert top == PlacementMargin(8.0, None)  # stands at the cap: no direction fails
    _, coarse = _placement(
        cuboid(0, 0, None, CUBE), cuboid(3.05, 0.05, None, CUBE), cap_mm=16.0, resolution_mm=1.0
    )
    assert coarse == PlacementMargin(9.0, 0.0)


def test_a_tower_offset_towards_y_tips_towards_y_as_one_offset_towards_x_does_towards_x():
    # the top (25 x 25 x 100) 10 mm past the base's centre in +y: tan θ = (12.5 - 10) / 50
    _, top = _tilt(cuboid(0, 0, None, CUBE), cuboid(0, 10, None, (25, 25, 100)))
    assert top.degrees == pytest.approx(_deg(2.5 / 50), abs=1e-6)
    assert top.direction_deg == 90.0


def test_a_grippier_table_lets_the_squat_block_take_more_tilt():
    # μ = 1 (lateral friction 1 on both sides): it slides at atan(μ cos(π/8)) of the 8-edge
    # pyramid (the cube would tip only at atan(b/h) = 45°)
    grippy = replace(PHYSICS, lateral_friction=1.0)
    (margin,) = _tilt(cuboid(0, 0, None, CUBE), params=grippy)
    assert margin.degrees == pytest.approx(_deg(math.cos(math.pi / 8)), abs=1e-6)


def test_tilt_directions_on_the_pyramids_edges_see_the_full_friction():
    # 8 directions from +x lie on the 8 edges of the friction pyramid: the whole μ holds
    (margin,) = _tilt(cuboid(0, 0, None, CUBE), directions=8)
    assert margin.degrees == pytest.approx(_deg(MU), abs=1e-6)
    assert margin.direction_deg == 0.0


def _solves(monkeypatch) -> list[int]:
    """The number of sub-problems of every margin LP solved from now on."""
    sizes: list[int] = []
    solve = margins_module._StackedLP.solve

    def counted(lp):
        sizes.append(len(lp.extras))
        return solve(lp)

    monkeypatch.setattr(margins_module._StackedLP, "solve", counted)
    return sizes


def test_each_prefix_tilt_margin_is_one_lp_of_its_directions(monkeypatch):
    solved = _solves(monkeypatch)
    _tilt(cuboid(0, 0, None, CUBE), cuboid(3, 0, None, CUBE), cuboid(6, 0, None, CUBE))
    assert solved == [16, 16, 16]


def test_wide_structures_solve_their_directions_in_stacks_of_bounded_width(monkeypatch):
    # a column of three: 32, 64 and 96 force columns for its prefixes, so stacks of at most
    # 250 columns hold 7, 3 and 2 directions; the margins are those of one wide LP each
    top = cuboid(8, 0, None, (25, 25, 100))  # tips towards +x, 8.5 mm from the edge below
    blocks = (cuboid(0, 0, None, CUBE), cuboid(4, 0, None, CUBE), top)
    wide = _tilt(*blocks)
    monkeypatch.setattr(margins_module, "TILT_STACK_COLUMNS", 250)
    solved = _solves(monkeypatch)
    assert _same_margins(_tilt(*blocks), wide)
    assert solved == [7, 7, 2] + [3] * 5 + [1] + [2] * 8
    monkeypatch.setattr(margins_module, "TILT_STACK_COLUMNS", 1)  # narrower than one: alone
    solved.clear()
    assert _same_margins(_tilt(*blocks), wide)
    assert solved == [1] * 48


def _same_margins(found, expected) -> bool:
    """Equal margins; and the same worst direction where it is one (the whole: +x), not one
    of those in which a squat prefix slides alike."""
    assert expected[-1].direction_deg == 0.0
    return found[-1].direction_deg == 0.0 and all(
        f.degrees == pytest.approx(e.degrees, abs=1e-9)
        for f, e in zip(found, expected, strict=True)
    )


def test_placement_bisects_from_the_cap_to_the_resolution_in_one_lp_per_probe(monkeypatch):
    # 25.6 mm down to 0.1: one LP at the cap, then 8 halvings (25.6 / 2**8 = 0.1); the base
    # rests on the table alone: no LP; at the cap the top fails in 3 of the 8 directions
    solved = _solves(monkeypatch)
    _, top = _placement(cuboid(0, 0, None, CUBE), cuboid(3.05, 0.05, None, CUBE))
    assert top == PlacementMargin(9.4, 0.0)
    assert len(solved) == 9 and solved[0] == 8


def test_blocks_alone_on_the_table_have_the_cap_without_an_lp(monkeypatch):
    solved = _solves(monkeypatch)
    margins = _placement(cuboid(0, 0, None, CUBE), cuboid(60, 0, None, CUBE))
    assert margins == [PlacementMargin(PLACEMENT_MARGIN_CAP_MM, None)] * 2
    assert solved == []


def test_a_wall_in_plus_y_blocks_that_direction():
    # the top cube 9.45 mm from the base's +y edge; a wall 1.2 mm beyond its +y face: it
    # cannot go that way, so the worst becomes +x, 12.45 mm to the edge (12.4 on the grid)
    base = cuboid(0, 0, None, CUBE)
    top = cuboid(0.05, 3.05, None, CUBE)
    wall = cuboid(0, 3.05 + 12.5 + 1.2 + 12.5, None, (25, 25, 50))
    assert _placement(base, top)[1] == PlacementMargin(9.4, 90.0)
    assert _placement(base, wall, top)[2] == PlacementMargin(12.4, 0.0)


def test_the_placement_margin_is_the_exact_distance_on_the_grid_far_from_the_centre():
    # a cube at x = 3.01 on a 50 x 50 base: 21.99 mm to the +x edge, so 21.9 stands and 22.0
    # falls (every other direction is further or beyond the cap)
    base = cuboid(0, 0, None, (50, 50, 25))
    _, top = _placement(base, cuboid(3.01, 0, None, CUBE))
    assert top == PlacementMargin(21.9, 0.0)


def test_a_block_that_props_an_earlier_overhang_has_a_margin():
    # a cube 2.5 mm past its post's edge rests on a second post too (1 mm beside the first):
    # it stands only with that post. Moved +x, the second post keeps holding the overhang
    # until their overlap (14 mm x 24.95 mm) is down to the 1 mm² of a contact: at 13.96 mm
    # (13.9 on the grid); towards -x it meets the first post (blocked); sideways the hull of
    # the two supports keeps the cube's centre
    first = cuboid(0, 0, 25, (25, 25, 50))
    cube = cuboid(15, 0.05, 62.5, CUBE)
    prop = cuboid(26, 0, 25, (25, 25, 50))
    margins = _placement(first, cube, prop)
    assert [m.mm for m in margins[:2]] == [PLACEMENT_MARGIN_CAP_MM, 0.0]  # the cube alone falls
    assert margins[2] == PlacementMargin(13.9, 0.0)


def test_how_far_a_top_held_by_a_wall_can_slide_along_it_depends_on_the_friction():
    # the top cube overhangs its post by 3 mm into a wall beside it: the wall's push and the
    # post's friction hold it (3 / 25 < μ). Sliding along the wall (+y) it keeps less and less
    # of the wall's face; how far it gets depends on μ and on the friction pyramid
    post = cuboid(0, 0, 25, (25, 25, 50))
    wall = cuboid(15.5 + 25, 0, 37.5, (25, 25, 75))
    top = cuboid(15.5, 0, 62.5, CUBE)
    grippy = replace(PHYSICS, lateral_friction=1.0)
    assert _placement(post, wall, top)[2] == PlacementMargin(13.4, 90.0)
    assert _placement(post, wall, top, facets=4)[2] == PlacementMargin(13.3, 90.0)
    resolved = resolve_heights(plan(post, wall, top))
    standing = [r.equilibrium for r in prefix_equilibria(resolved, grippy)]
    assert placement_margins(resolved, standing, params=grippy)[2] == PlacementMargin(17.6, 135.0)
