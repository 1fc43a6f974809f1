"""Blocks where they stand: a toppled block's box, a block that dropped is out of place."""

from __future__ import annotations

import math

import pytest

from idfra.plan import AssemblyPlan
from idfra.shape import poses_from_build, poses_from_plan
from tests.agents.builds import outcome


def _post() -> AssemblyPlan:
    block = {"name": "post", "shape": "cuboid", "dimensions": [20, 40, 60], "position": [0, 0]}
    return AssemblyPlan.model_validate({"blocks": [block]})


def test_planned_pose_is_the_block_centre_with_its_extents() -> None:
    (post,) = poses_from_plan(_post())
    assert post.centre == (0, 0, 30) and post.extents == pytest.approx((20, 40, 60))
    assert post.in_place


def test_a_post_tipped_over_lies_on_its_narrow_side_and_is_out_of_place() -> None:
    plan = _post()
    (post,) = poses_from_build(
        plan, [outcome(0, "post", (0, 0, 30), (35, 0, 10), turned_rad=math.pi / 2)]
    )
    assert post.extents == pytest.approx((60, 40, 20))
    assert post.top == pytest.approx(20) and not post.in_place


def test_a_block_the_robot_never_built_is_absent() -> None:
    assert poses_from_build(_post(), []) == []


def _slab() -> AssemblyPlan:
    """A 60 x 20 slab, 10 mm thick, on the table (wider along x than along y)."""
    block = {"name": "slab", "shape": "cuboid", "dimensions": [60, 20, 10], "position": [0, 0]}
    return AssemblyPlan.model_validate({"blocks": [block]})


def test_a_block_wider_along_x_tips_over_its_y_side():
    (slab,) = poses_from_build(
        _slab(), [outcome(0, "slab", (0, 0, 5), (0, 0, 10), turned_rad=math.pi / 2)]
    )
    assert slab.extents == pytest.approx((60, 10, 20))
    assert not slab.in_place


def test_a_tilt_at_the_tolerance_keeps_the_planned_box_and_the_block_in_place():
    (post,) = poses_from_build(
        _post(), [outcome(0, "post", (0, 0, 30), (0, 0, 30), turned_rad=0.3)]
    )
    assert post.extents == pytest.approx((20, 40, 60)) and post.in_place
    (tipped,) = poses_from_build(
        _post(), [outcome(0, "post", (0, 0, 30), (0, 0, 30), turned_rad=0.31)]
    )
    c, s = math.cos(0.31), math.sin(0.31)
    assert tipped.extents == pytest.approx((20 * c + 60 * s, 40, 60 * c + 20 * s))
    assert not tipped.in_place


def test_a_block_10_mm_below_its_planned_height_is_in_place_and_further_is_dropped():
    (held,) = poses_from_build(_post(), [outcome(0, "post", (0, 0, 30), (5, -3, 20))])
    assert held.centre == (5.0, -3.0, 20.0) and held.in_place
    (dropped,) = poses_from_build(_post(), [outcome(0, "post", (0, 0, 30), (0, 0, 19.5))])
    assert not dropped.in_place


def test_outcomes_of_no_plan_block_are_left_out():
    class Report:
        def __init__(self, index: object, final_mm: object) -> None:
            self.index, self.final_mm = index, final_mm

    kept = outcome(0, "post", (0, 0, 30), (0, 0, 30))
    odd = [Report(1, (0, 0, 30)), Report(-1, (0, 0, 30)), Report("0", (0, 0, 30)), Report(0, None)]
    built = poses_from_build(_post(), [*odd, kept])
    assert [(b.index, b.name, b.in_place) for b in built] == [(0, "post", True)]


def test_a_report_without_a_tilt_counts_as_upright():
    class Report:
        index, final_mm, orientation_error_rad = 0, (0.0, 0.0, 30.0), None

    (post,) = poses_from_build(_post(), [Report()])
    assert post.in_place and post.extents == pytest.approx((20, 40, 60))


def test_a_yawed_block_plans_its_footprint_box_and_spans_from_its_centre():
    block = {"name": "post", "shape": "cuboid", "dimensions": [20, 40, 60],
             "position": [100, 50], "yaw": 90}  # fmt: skip
    (post,) = poses_from_plan(AssemblyPlan.model_validate({"blocks": [block]}))
    assert post.extents == pytest.approx((40, 20, 60))
    assert post.span(0) == pytest.approx((80, 120)) and post.span(1) == pytest.approx((40, 60))
    assert (post.bottom, post.top) == pytest.approx((0, 60))


def test_a_square_post_and_a_slab_tip_by_the_angle_over_the_right_side():
    square = {"name": "post", "shape": "cuboid", "dimensions": [20, 20, 60], "position": [0, 0]}
    plan = AssemblyPlan.model_validate({"blocks": [square]})
    (post,) = poses_from_build(plan, [outcome(0, "post", (0, 0, 30), (0, 0, 30), turned_rad=0.5)])
    c, s = math.cos(0.5), math.sin(0.5)
    assert post.extents == pytest.approx((20 * c + 60 * s, 20, 60 * c + 20 * s))
    (slab,) = poses_from_build(_slab(), [outcome(0, "slab", (0, 0, 5), (0, 0, 5), turned_rad=0.5)])
    assert slab.extents == pytest.approx((60, 20 * c + 10 * s, 10 * c + 20 * s))


def test_an_outcome_without_an_index_is_left_out():
    class Report:
        final_mm = (0.0, 0.0, 30.0)

    assert poses_from_build(_post(), [Report()]) == []
