import pytest

from idfra.geometry import (
    COM_OUTSIDE_SUPPORT,
    FLOATING,
    GROUND,
    OUT_OF_WORKSPACE,
    OVERHANG,
    OVERLAP,
    analyse,
    resolve_heights,
)
from tests.plans import cuboid, cylinder, plan

CUBE = (25, 25, 25)


def report(*blocks):
    return analyse(resolve_heights(plan(*blocks)))


def test_cube_on_table_rests_on_ground():
    (only,) = report(cuboid(0, 0, 12.5, CUBE))
    assert only.supports == [GROUND] and not only.errors and not only.warnings


def test_floating_cube_is_an_error():
    (only,) = report(cuboid(0, 0, 20, CUBE))
    assert FLOATING in only.errors


def test_small_gap_is_still_a_support():
    _, top = report(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 38.9, CUBE))
    assert top.supports == [0] and not top.errors


def test_interpenetrating_blocks_overlap():
    a, b = report(cuboid(0, 0, 12.5, CUBE), cuboid(10, 0, 12.5, CUBE))
    assert OVERLAP in a.errors and OVERLAP in b.errors


def test_side_by_side_blocks_do_not_overlap():
    a, b = report(cuboid(0, 0, 12.5, CUBE), cuboid(25.5, 0, 12.5, CUBE))
    assert not a.errors and not b.errors


def test_block_sunk_into_table_overlaps():
    (only,) = report(cuboid(0, 0, 8, CUBE))
    assert OVERLAP in only.errors


def test_block_off_the_build_area():
    (only,) = report(cuboid(105, 0, 12.5, CUBE))
    assert OUT_OF_WORKSPACE in only.errors


def test_cantilever_overhangs_and_centre_of_mass_outside():
    _, top = report(cuboid(0, 0, 12.5, CUBE), cuboid(20, 0, 37.5, CUBE))
    assert top.supports == [0]
    assert OVERHANG in top.warnings and COM_OUTSIDE_SUPPORT in top.warnings


def test_slight_offset_overhangs_but_centre_is_supported():
    _, top = report(cuboid(0, 0, 12.5, CUBE), cuboid(8, 0, 37.5, CUBE))
    assert OVERHANG in top.warnings and COM_OUTSIDE_SUPPORT not in top.warnings


def test_deck_between_two_piers_is_not_an_overhang():
    blocks = report(
        cuboid(-37.5, 0, 25, (25, 25, 50)),
        cuboid(37.5, 0, 25, (25, 25, 50)),
        cuboid(0, 0, None, (100, 25, 25)),
    )
    assert blocks[2].supports == [0, 1]
    assert not blocks[2].warnings and not blocks[2].errors


def test_yaw_rotates_the_footprint():
    # a 100 mm beam turned 90° no longer reaches a block 40 mm along x
    _, beam = report(cuboid(40, 0, 12.5, CUBE), cuboid(0, 0, 37.5, (100, 25, 25), yaw=90))
    assert beam.supports == [] and FLOATING in beam.errors


def test_missing_z_comes_from_earlier_supports():
    resolved = resolve_heights(
        plan(
            cuboid(0, 0, None, (90, 70, 20)),
            cylinder(0, 0, None, 20, 40),
            cuboid(60, 60, None, CUBE),
        )
    )
    assert [b.position.z for b in resolved.blocks] == pytest.approx([10, 40, 12.5])


def test_hundreds_of_blocks_are_analysed_one_report_each():
    from idfra.config import MAX_PLAN_BLOCKS

    many = [
        cuboid(-90 + 30 * (i % 7), -90 + 30 * ((i // 7) % 7), 12.5 + 25 * (i // 49), CUBE)
        for i in range(MAX_PLAN_BLOCKS)
    ]
    reports = report(*many)
    assert [r.index for r in reports] == list(range(MAX_PLAN_BLOCKS))
    assert all(r.supports and not r.errors for r in reports)


def test_footprints_have_the_planned_size_turned_by_the_yaw_in_degrees():
    from idfra.config import DISC_SEGMENTS
    from idfra.geometry import footprint
    from idfra.plan import parse_plan

    flat, turned, disc = parse_plan(
        [
            cuboid(10, -5, 10, (40, 20, 20)),
            cuboid(10, -5, 10, (40, 20, 20), yaw=90),
            cylinder(3, 4, 5, 15, 10),
        ],
        source="t",
    ).blocks
    assert footprint(flat).bounds == pytest.approx((-10, -15, 30, 5))
    assert footprint(turned).bounds == pytest.approx((0, -25, 20, 15))
    circle = footprint(disc)
    assert circle.bounds == pytest.approx((-12, -11, 18, 19))
    assert len(circle.exterior.coords) == DISC_SEGMENTS + 1
    assert circle.area == pytest.approx(3.14159 * 15**2, rel=0.005)


def test_details_say_by_how_much_a_block_floats_sinks_or_interpenetrates():
    _, floating = report(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 40.5, CUBE))
    assert floating.details == ["floating: bottom 3.0 mm above the surface below"]
    (sunk,) = report(cuboid(0, 0, 11, CUBE))
    assert sunk.details == ["overlap: bottom 1.5 mm into the table"]
    a, _ = report(cuboid(0, 0, 12.5, CUBE), cuboid(10, 0, 12.5, CUBE))
    assert a.details == ["overlap: interpenetrates block 1 by 15.0 mm"]


def test_a_millimetre_into_the_table_is_within_tolerance():
    (only,) = report(cuboid(0, 0, 11.5, CUBE))
    assert only.supports == [GROUND] and only.errors == []


def test_a_block_on_one_block_is_still_checked_against_the_next():
    slab, tower, cube = report(
        cuboid(0, 0, 5, (40, 25, 10)),
        cuboid(32.5, 0, 25, (25, 25, 50)),
        cuboid(15, 0, 22.5, CUBE),
    )
    assert cube.supports == [0]
    assert cube.errors == [OVERLAP]
    assert cube.details[0] == "overlap: interpenetrates block 1 by 7.5 mm"
    assert slab.errors == [] and OVERLAP in tower.errors


def test_the_build_area_edge_and_height_limit_are_inclusive():
    from idfra.config import BUILD_AREA_HALF_MM, MAX_BUILD_HEIGHT_MM

    inside = BUILD_AREA_HALF_MM - 12.5
    (edge,) = report(cuboid(inside, -inside, 12.5, CUBE))
    assert edge.errors == []
    (out,) = report(cuboid(inside + 0.5, 0, 12.5, CUBE))
    assert out.errors == [OUT_OF_WORKSPACE]
    top = MAX_BUILD_HEIGHT_MM
    _, at_limit = report(cuboid(0, 0, top / 2 - 12.5, (25, 25, top - 25)), cuboid(0, 0, None, CUBE))
    assert at_limit.errors == []
    assert report(cuboid(0, 0, top / 2, (25, 25, top + 1)))[0].errors == [OUT_OF_WORKSPACE]


def test_a_floating_block_gets_no_support_warnings():
    (only,) = report(cuboid(0, 0, 30, CUBE))
    assert only.errors == [FLOATING]
    assert only.warnings == []


def test_details_say_how_much_overhangs_and_how_far_the_centre_is_outside():
    _, shifted = report(cuboid(0, 0, 12.5, CUBE), cuboid(10, 0, 37.5, CUBE))
    assert shifted.details == ["overhang: 40% of the bottom face is beyond its supports"]
    _, past = report(cuboid(0, 0, 12.5, CUBE), cuboid(15, 0, 37.5, CUBE))
    assert past.details == [
        "overhang: 60% of the bottom face is beyond its supports",
        "com_outside_support: centre of mass 2.5 mm outside its support",
    ]
    (out,) = report(cuboid(200, 0, 12.5, CUBE))
    assert out.details == [
        "out_of_workspace: outside the build area (|x|, |y| <= 110 mm, top <= 400 mm)"
    ]


def test_a_bottom_exactly_the_contact_tolerance_above_a_surface_rests_on_it():
    from idfra.config import CONTACT_TOL_MM

    (low,) = report(cuboid(0, 0, 12.5 + CONTACT_TOL_MM, CUBE))
    assert low.supports == [GROUND] and low.errors == []
    _, upper = report(cuboid(0, 0, 12.5, CUBE), cuboid(0, 0, 37.5 + CONTACT_TOL_MM, CUBE))
    assert upper.supports == [0] and upper.errors == []


def test_a_footprint_is_made_once_per_shape_size_and_pose():
    from idfra.geometry import _footprint, footprint

    blocks = plan(
        cuboid(10, 0, 12.5, (25, 25, 25)),
        cuboid(10, 0, 37.5, (25, 25, 25)),  # the same print, higher up
        cuboid(10, 0, 12.5, (25, 25, 25), yaw=30),
        cuboid(10, 0, 12.5, (25, 30, 25)),
        cuboid(11, 0, 12.5, (25, 25, 25)),
        cylinder(10, 0, 12.5, 12.5, 25),
    ).blocks
    prints = [footprint(b) for b in blocks]
    assert prints[0] is prints[1] is footprint(blocks[0])
    assert len({id(p) for p in prints}) == 5
    for block, made in zip(blocks, prints, strict=True):
        ex, ey, _ = block.extents_mm
        fresh = _footprint.__wrapped__(
            block.shape, ex, ey, block.position.x, block.position.y, block.yaw
        )
        assert made.equals_exact(fresh, 0.0)
    assert [round(p.area, 6) for p in prints[:5]] == [625.0, 625.0, 625.0, 750.0, 625.0]
    assert prints[2].bounds != prints[0].bounds and prints[4].bounds[0] == -1.5


def test_an_overlap_of_exactly_the_least_contact_area_is_an_edge_touch():
    # a 1 x 1 mm corner over the cube below: not enough to rest on, nor to be supported by
    _, corner = report(cuboid(0, 0, 12.5, CUBE), cuboid(24, 24, None, CUBE))
    assert corner.supports == [GROUND]
    (_, on_corner) = report(cuboid(0, 0, 12.5, CUBE), cuboid(24, 24, 37.5, CUBE))
    assert on_corner.supports == [] and on_corner.errors == [FLOATING]
    (_, on_more) = report(cuboid(0, 0, 12.5, CUBE), cuboid(23.9, 24, 37.5, CUBE))
    assert on_more.supports == [0] and on_more.errors == []


def test_a_bottom_above_the_table_floats_by_its_height():
    (only,) = report(cuboid(0, 0, 15, CUBE))  # 2.5 mm up: past the contact tolerance
    assert only.supports == [] and only.errors == [FLOATING]
    assert only.details == ["floating: bottom 2.5 mm above the surface below"]


def test_a_block_sunk_past_the_contact_tolerance_overlaps_and_does_not_float():
    (only,) = report(cuboid(0, 0, 9.5, CUBE))  # 3 mm into the table
    assert only.supports == [] and only.errors == [OVERLAP]


def test_an_interpenetration_is_its_narrow_width_whichever_way_it_lies():
    for across in ((23, 0), (0, 23)):  # 2 mm into each other, along x and along y
        a, _ = report(cuboid(0, 0, 12.5, CUBE), cuboid(*across, 12.5, CUBE))
        assert a.details == ["overlap: interpenetrates block 1 by 2.0 mm"]
    # exactly the tolerance (1 mm) is not an overlap
    a, b = report(cuboid(0, 0, 12.5, CUBE), cuboid(24, 0, 12.5, CUBE))
    assert a.errors == [] and b.errors == []


def test_the_overhang_and_centre_limits_are_exclusive():
    # 0.25 mm out: 6.25 mm², 1 % of the bottom face, beyond its support: not an overhang
    (_, top) = report(cuboid(0, 0, 12.5, CUBE), cuboid(0.25, 0, 37.5, CUBE))
    assert top.warnings == []
    (_, top) = report(cuboid(0, 0, 12.5, CUBE), cuboid(0.3, 0, 37.5, CUBE))
    assert top.warnings == [OVERHANG]
    # the centre 0.5 mm beyond the support's edge (12.5 mm out) is still inside
    (_, top) = report(cuboid(0, 0, 12.5, CUBE), cuboid(13, 0, 37.5, CUBE))
    assert top.warnings == [OVERHANG]
    (_, top) = report(cuboid(0, 0, 12.5, CUBE), cuboid(13.01, 0, 37.5, CUBE))
    assert top.warnings == [OVERHANG, COM_OUTSIDE_SUPPORT]
