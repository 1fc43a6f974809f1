"""Reachability in plan order: the column above a target, and an order that avoids it."""

from __future__ import annotations

import pytest

from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import AssemblyPlan
from idfra.reach import (
    UNREACHABLE,
    Reachability,
    obstructions,
    order_for_reach,
    reachability,
    reorder,
    suggest_order,
    unreachable_detail,
)
from tests.plans import cuboid, plan

PILLAR = (25, 25, 50)
LINTEL = (100, 25, 25)


def arch_with_infill():
    """Two pillars, a lintel on them, then a block under the lintel, placed last."""
    return plan(
        cuboid(-37.5, 0, 25, PILLAR, name="left"),
        cuboid(37.5, 0, 25, PILLAR, name="right"),
        cuboid(0, 0, 62.5, LINTEL, name="lintel"),
        cuboid(0, 0, 25, PILLAR, name="infill"),
    )


def test_the_infill_under_the_lintel_is_unreachable_and_an_order_is_suggested():
    arch = arch_with_infill()
    reach = reachability(arch)
    assert reach.blocked_by == {3: [2]}
    assert reach.unreachable == [3]
    assert reach.suggested_order == [0, 1, 3, 2]
    detail = unreachable_detail(arch, 3, reach)
    assert detail.startswith("block 3 (infill) cannot be lowered straight onto its target")
    assert "2 (lintel)" in detail and detail.endswith(
        "fix: build in the order 0, 1, 3, 2 (reachable and stable at every step)"
    )


def test_check_reports_the_unreachable_block_as_a_field_error_with_the_order():
    result = check_plan(arch_with_infill(), load_blockset("printed"), stability="statics")
    report = result.report
    assert report.ok is False
    assert report.equilibrium is True and report.equilibrium_in_order is True
    assert [b.errors for b in report.blocks] == [[], [], [], [UNREACHABLE]]
    assert report.unreachable == [3]
    assert report.suggested_order == [0, 1, 3, 2]
    assert result.details[3][0].startswith("unreachable: block 3 (infill)")
    # the suggested order passes the same check
    ordered = check_plan(reorder(result.plan, [0, 1, 3, 2]), load_blockset("printed"))
    assert ordered.report.ok is True
    assert ordered.report.unreachable == [] and ordered.report.suggested_order is None


def test_a_reachable_plan_has_no_error_and_no_search():
    built_first = reorder(arch_with_infill(), [0, 1, 3, 2])
    reach = reachability(built_first)
    assert reach.blocked_by == {} and reach.searched is False and reach.suggested_order is None
    assert order_for_reach(built_first) == (built_first, None)


def test_a_tall_tower_beside_a_later_low_block_is_in_the_wrists_column():
    tower = [cuboid(0, 0, 25 + 50 * k, PILLAR, name=f"t{k}") for k in range(4)]  # top 200 mm
    near = plan(*tower, cuboid(45, 0, 12.5, (25, 25, 25), name="low"))  # wrist disc r 55
    far = plan(*tower, cuboid(75, 0, 12.5, (25, 25, 25), name="low"))
    # the flange is 120 mm above the low top (25 mm): the blocks reaching above 147 mm count
    assert reachability(near).blocked_by == {4: [2, 3]}
    assert reachability(near).suggested_order == [0, 1, 4, 2, 3]  # as planned where it can
    assert reachability(far).blocked_by == {}
    # a tower 100 mm tall stays below the flange of a cup on the low block's top (25 + 120)
    short = plan(*tower[:2], cuboid(45, 0, 12.5, (25, 25, 25), name="low"))
    assert reachability(short).blocked_by == {}


def test_blocks_beside_or_below_are_not_in_the_way():
    row = plan(
        cuboid(0, 0, 12.5, (25, 25, 25)),
        cuboid(25, 0, 12.5, (25, 25, 25)),  # touching side by side
        cuboid(12.5, 0, 37.5, (50, 25, 25)),  # on both
    )
    assert obstructions(row) == {0: {2}, 1: {2}, 2: set()}
    assert reachability(row).blocked_by == {}


def test_no_order_when_every_reachable_order_falls():
    # the lintel off-centre on the infill: the infill first leaves the lintel unbalanced
    lopsided = plan(cuboid(0, 0, 62.5, LINTEL, name="lintel"), cuboid(30, 0, 25, PILLAR))
    reach = reachability(lopsided)
    assert reach.blocked_by == {1: [0]}
    assert reach.searched is True and reach.suggested_order is None
    assert unreachable_detail(lopsided, 1, reach).endswith(
        "fix: place block 1 before block(s) 0, or move it out of their column (no order of "
        "these blocks that is both reachable and stable at every step was found)"
    )
    assert order_for_reach(lopsided) == (lopsided, None)


def test_the_search_is_bounded_by_its_solves():
    arch = arch_with_infill()
    blockers = obstructions(arch)
    assert suggest_order(arch, blockers, max_solves=4) == [0, 1, 3, 2]
    assert suggest_order(arch, blockers, max_solves=3) is None
    assert suggest_order(arch, blockers, max_solves=0) is None


def test_the_search_takes_the_prefixes_it_is_given_and_counts_them_as_solves(monkeypatch):
    import idfra.reach as reach_module

    arch = arch_with_infill()
    blockers = obstructions(arch)
    solved: list[list[int]] = []
    stands = reach_module._stands

    def counted(plan_, members):
        solved.append(sorted(members))
        return stands(plan_, members)

    monkeypatch.setattr(reach_module, "_stands", counted)
    assert suggest_order(arch, blockers) == [0, 1, 3, 2]
    assert solved == [[0], [0, 1], [0, 1, 3], [0, 1, 2, 3]]
    solved.clear()
    prefixes = {frozenset({0}): True, frozenset({0, 1}): True, frozenset({0, 1, 2, 3}): True}
    assert suggest_order(arch, blockers, known=prefixes) == [0, 1, 3, 2]
    assert solved == [[0, 1, 3]]  # the one set that is not a prefix of the plan
    # a given set spends the budget as a solve would: the same answers at every bound
    assert suggest_order(arch, blockers, max_solves=4, known=prefixes) == [0, 1, 3, 2]
    assert suggest_order(arch, blockers, max_solves=3, known=prefixes) is None
    # what it is given is what it takes: with the pillars said to fall, it goes round them
    falling = {**prefixes, frozenset({0, 1}): False}
    assert suggest_order(arch, blockers, known=falling) == [0, 3, 1, 2]
    solved.clear()
    reach = reachability(arch, prefix_standing=[True, True, True, True])
    assert reach.suggested_order == [0, 1, 3, 2] and solved == [[0, 1, 3]]


def test_the_arch_anywhere_on_the_table_has_the_same_blocked_infill_and_order():
    for dx, dy in ((100, -60), (-100, 60)):
        moved = plan(
            *(
                cuboid(b.position.x + dx, b.position.y + dy, b.position.z, dims, name=b.name)
                for b, dims in zip(
                    arch_with_infill().blocks, (PILLAR, PILLAR, LINTEL, PILLAR), strict=True
                )
            )
        )
        reach = reachability(moved)
        assert reach.blocked_by == {3: [2]} and reach.suggested_order == [0, 1, 3, 2]


def test_a_neighbour_reaching_into_the_held_block_from_below_is_not_in_its_way():
    # a post overlapping the cube's side by 0.4 mm (a collision the geometry check reports)
    # rises past the cube's top but starts below it, clear of the rod (12 mm around the
    # centre) and below the flange
    cube_then_post = plan(cuboid(0, 0, 12.5, (25, 25, 25)), cuboid(24.6, 0, 25, PILLAR))
    assert obstructions(cube_then_post)[0] == set()
    # the same from 5 mm below the cube's top (a 30 mm post from 20 to 50 mm)
    high_post = plan(cuboid(0, 0, 12.5, (25, 25, 25)), cuboid(24.6, 0, 35, (25, 25, 30)))
    assert obstructions(high_post)[0] == set()


def test_an_overhang_over_a_corner_of_the_held_block_is_in_its_way():
    # a cube on a post overhangs the held cube's corner (x, y <= -9: 3.5 x 3.5 mm of its
    # footprint) at the height of its top: clear of the rod (12 mm around the centre, 12.7 mm
    # from that corner) and far below the flange, it is in the held block's own column
    overhang = plan(
        cuboid(-30, -30, 12.5, (25, 25, 25), name="post"),
        cuboid(-21.5, -21.5, 37.5, (25, 25, 25), name="over"),
        cuboid(0, 0, 12.5, (25, 25, 25), name="held"),
    )
    assert reachability(overhang, suggest=False).blocked_by == {2: [1]}


def test_the_wrists_column_starts_the_tool_length_above_the_held_blocks_top():
    # the flange is 120 mm above the low block's top (25 mm); a post beside it counts once it
    # reaches more than the contact tolerance (2 mm) above that: 147 mm
    def beside(height_mm: float) -> AssemblyPlan:
        return plan(
            cuboid(0, 0, height_mm / 2, (25, 25, height_mm), name="post"),
            cuboid(45, 0, 12.5, (25, 25, 25), name="low"),
        )

    assert reachability(beside(146.9), suggest=False).blocked_by == {}
    assert reachability(beside(147.1), suggest=False).blocked_by == {1: [0]}


def test_the_detail_names_every_block_in_the_way_by_index_and_name():
    tower = [cuboid(0, 0, 25 + 50 * k, PILLAR, name=f"t{k}") for k in range(4)]
    near = plan(*tower, cuboid(45, 0, 12.5, (25, 25, 25), name=""))
    reach = reachability(near)
    assert unreachable_detail(near, 4, reach) == (
        "block 4 cannot be lowered straight onto its target: block(s) 2 (t2), 3 (t3), placed "
        "earlier, stand in the column of the held block, the cup or the wrist; fix: build in "
        "the order 0, 1, 4, 2, 3 (reachable and stable at every step)"
    )
    unsolved = Reachability(blocked_by={4: [2, 3]}, suggested_order=None, searched=True)
    assert unreachable_detail(near, 4, unsolved).endswith(
        "; fix: place block 4 before block(s) 2, 3, or move it out of their column (no order "
        "of these blocks that is both reachable and stable at every step was found)"
    )


def test_an_order_that_is_not_a_permutation_is_refused_naming_it():
    with pytest.raises(
        ValueError, match=r"^order \[0, 0, 1, 2\] is not a permutation of the plan's blocks$"
    ):
        reorder(arch_with_infill(), [0, 0, 1, 2])


def test_a_discs_box_holds_its_polygon_and_the_polygon_is_the_buffered_centre():
    from shapely.geometry import Point

    from idfra.reach import _Column

    for x, y, radius in ((0.0, 0.0, 12.0), (-90.0, 37.3, 55.0), (1e-3, -110.0, 12.0)):
        column = _Column((x, y, radius), 10.0)
        disc = Point(x, y).buffer(radius)
        low_x, low_y, high_x, high_y = disc.bounds
        assert column.bounds[0] < low_x and column.bounds[1] < low_y
        assert column.bounds[2] > high_x and column.bounds[3] > high_y
        assert column.bounds[2] - high_x < 1e-5 and low_x - column.bounds[0] < 1e-5
        assert column.area.equals_exact(disc, 0.0) and column.area is column.area
