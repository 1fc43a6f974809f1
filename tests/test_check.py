"""`check_plan`: one report of inventory, geometry and physics, block by block, with the
stability checks it is asked for (statics, simulation, both)."""

from __future__ import annotations

import json

from idfra.blocks import load_blockset
from idfra.check import check_plan
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)
GIRAFFE = load_blockset("giraffe")


def test_a_good_plan_is_ok_with_every_block_placed_and_measured():
    result = check_plan(plan(cuboid(0, 0, None, CUBE), cuboid(0, 0, None, CUBE)), GIRAFFE)
    report = result.report
    assert (report.ok, report.schema_ok, report.stable, report.stable_in_order) == (
        True,
        True,
        True,
        True,
    )
    assert report.missing_blocks == []
    assert [b.instance for b in report.blocks] == ["25x25x25-cuboid_1", "25x25x25-cuboid_2"]
    assert [b.supports for b in report.blocks] == [["ground"], [0]]
    assert result.plan.blocks[1].position.z == 37.5  # the resolved heights are kept
    for block in report.blocks:
        assert 0 <= block.displacement_mm < 1.0
        assert block.displacement_mm == round(block.displacement_mm, 3)
        assert block.rotation_change_rad == round(block.rotation_change_rad, 5)
    assert report.max_displacement_mm == max(b.displacement_mm for b in report.blocks)
    assert report.max_displacement_mm == round(report.max_displacement_mm, 3)
    assert json.loads(json.dumps(report.json_object()))["ok"] is True


def test_a_missing_block_alone_makes_a_standing_plan_not_ok():
    report = check_plan(plan(cuboid(0, 0, None, (33, 33, 10))), GIRAFFE).report
    assert report.stable is True and report.blocks[0].errors == []
    assert report.missing_blocks == ["33x33x10-cuboid_1"]
    assert report.blocks[0].instance is None
    assert report.ok is False


def test_a_geometry_error_alone_makes_a_standing_plan_not_ok():
    report = check_plan(plan(cuboid(200, 0, None, CUBE)), GIRAFFE).report  # off the build area
    assert report.stable is True and report.missing_blocks == []
    assert report.blocks[0].errors == ["out_of_workspace"]
    assert report.ok is False


def test_a_falling_plan_is_not_ok_and_not_stable_in_order():
    report = check_plan(plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE)), GIRAFFE).report
    assert report.stable is False and report.stable_in_order is False
    assert report.ok is False
    assert report.blocks[1].displacement_mm > 10
    assert report.max_displacement_mm == report.blocks[1].displacement_mm


def test_without_physics_nothing_is_claimed_about_stability():
    result = check_plan(plan(cuboid(0, 0, None, CUBE)), GIRAFFE, physics=False)
    report = result.report
    assert (report.stable, report.stable_in_order, report.max_displacement_mm) == (None, None, None)
    assert report.blocks[0].displacement_mm is None
    assert report.blocks[0].rotation_change_rad is None
    assert report.ok is False  # ok needs a stability verdict


def test_an_empty_plan_is_checked_without_a_simulation():
    report = check_plan(plan(), GIRAFFE).report
    assert report.blocks == [] and report.stable is None and report.ok is False


def test_geometry_details_are_kept_per_block_for_humans():
    result = check_plan(plan(cuboid(0, 0, 30, CUBE)), GIRAFFE, physics=False)
    assert result.details == {0: ["floating: bottom 17.5 mm above the surface below"]}


def _offset_tower(shift_mm: float):
    return plan(*[cuboid(i * shift_mm, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)])


def test_statics_alone_reports_the_unbalanced_block():
    report = check_plan(
        plan(cuboid(0, 0, 12.5, CUBE), cuboid(17, 0, 37.5, CUBE)), GIRAFFE, stability="statics"
    ).report
    assert report.equilibrium is False and report.unbalanced_blocks == [1]
    assert report.stable is None and not report.ok
    assert [b.balanced for b in report.blocks] == [True, False]


def test_ok_needs_both_checks_when_they_disagree():
    # statics: forces exist (each shift inside the edge); simulation: the tower creeps over
    tower = _offset_tower(4.4)
    printed = load_blockset("printed")
    statics = check_plan(tower, printed, stability="statics").report
    both = check_plan(tower, printed, stability="both").report
    assert statics.equilibrium is True and statics.ok is True
    assert both.equilibrium is True and both.stable is False and both.ok is False


def _staggered_tower(step_mm: float):
    return plan(*[cuboid(k * step_mm, 0, None, CUBE) for k in range(4)])


def test_a_tower_past_its_lowest_joint_names_the_blocks_it_carries():
    # blocks 1-3 together overhang block 0; the LP residual alone would blame block 3
    report = check_plan(_staggered_tower(6.5), GIRAFFE, stability="statics").report
    assert report.equilibrium is False
    assert [(j.upper, j.lower) for j in report.failing_contacts] == [(1, 0)]
    assert report.unbalanced_blocks == [1, 2, 3]
    assert [b.balanced for b in report.blocks] == [True, False, False, False]
    assert report.failure == ["blocks 1\u20133 tip off block 0 towards +x"]
    assert report.tilt_margin_deg is None and report.placement_margin_mm is None  # not asked


def test_margins_are_reported_per_block_and_for_the_plan_when_asked():
    report = check_plan(_staggered_tower(3.05), GIRAFFE, stability="statics", margins=True).report
    assert report.equilibrium is True and report.failing_contacts == [] and report.failure == []
    # block k is 3.05 past the one below: 12.5 - 3.05 = 9.45 mm to that edge (9.4 on the grid)
    assert [b.placement_margin_mm for b in report.blocks] == [25.6, 9.4, 9.4, 9.4]
    assert report.placement_margin_mm == 9.4
    tilts = [b.tilt_margin_deg for b in report.blocks]
    assert tilts[-1] == report.tilt_margin_deg
    assert len(tilts) == 4 and all(t is not None and t > 0 for t in tilts)


def test_the_simulation_alone_reports_no_margins_or_joints():
    report = check_plan(_staggered_tower(6.5), GIRAFFE, stability="sim", margins=True).report
    assert report.tilt_margin_deg is None and report.failing_contacts == []
    assert report.unbalanced_blocks == []


def test_margins_can_be_added_to_a_check_afterwards():
    from idfra.check import with_margins

    checked = check_plan(_staggered_tower(3.05), GIRAFFE, stability="statics")
    placement_only = with_margins(checked, tilt=False).report
    assert placement_only.placement_margin_mm == 9.4 and placement_only.tilt_margin_deg is None
    full = with_margins(checked).report
    direct = check_plan(_staggered_tower(3.05), GIRAFFE, stability="statics", margins=True)
    assert full == direct.report
    geometry_only = check_plan(_staggered_tower(3.05), GIRAFFE, physics=False)
    assert with_margins(geometry_only) is geometry_only  # no statics: nothing to add
