"""What the 3-D viewer is given for a plan."""

from __future__ import annotations

from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import parse_plan
from idfra.report.scene import scene_blocks


def test_blocks_keep_their_size_colour_and_yaw_and_missing_ones_are_flagged():
    plan = parse_plan(
        [
            {"name": "leg", "shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 50},
             "color": [1, 0, 0, 1], "position": {"x": 0, "y": 0}, "yaw": 30},
            {"name": "drum", "shape": "cylinder", "dimensions": {"radius": 7, "height": 3},
             "color": [0, 0, 1, 1], "position": {"x": 60, "y": 0}, "yaw": 0},
        ],
        source="test",
    )  # fmt: skip
    check = check_plan(plan, load_blockset("giraffe"), physics=False).report
    blocks = scene_blocks(plan, check)
    assert blocks[0]["size"] == [25, 25, 50] and blocks[0]["center"] == [0, 0, 25]
    assert blocks[0]["yaw"] == 30 and blocks[0]["color"] == [1, 0, 0]
    assert blocks[1]["shape"] == "cylinder" and blocks[1]["size"] == [14, 14, 3]
    assert [b["missing"] for b in blocks] == [False, True]  # the giraffe set has no such drum
    assert [b["missing"] for b in scene_blocks(plan, None)] == [False, False]
