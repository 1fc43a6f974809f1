"""The geometric snap of z onto supports."""

from __future__ import annotations

from idfra.agents.llm.snap import snap_heights
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    giraffe,
)


def test_snap_leaves_a_block_far_from_any_support_alone():
    blocks = giraffe(True)
    blocks[6]["position"]["z"] = 180.0  # 47.5 mm above the neck: not a slip, keep it
    plan, report = snap_heights(parse_plan(blocks, source="t"))
    assert plan.blocks[6].position.z == 180.0
    assert report.changed == [] and report.kept[0].gap_mm == 47.5
