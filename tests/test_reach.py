"""Reachability in plan order: the column above a target, and an order that avoids it."""

from __future__ import annotations

from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.reach import (
    UNREACHABLE,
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
