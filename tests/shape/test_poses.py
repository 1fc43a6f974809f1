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
