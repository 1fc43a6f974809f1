"""Tilt and placement margins against their closed forms (rigid blocks, PHYSICS μ = 0.25)."""

import math

import pytest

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
