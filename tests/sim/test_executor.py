"""The robot builds: suction keeps poses, blocks land where planned, failures are events."""

from __future__ import annotations

import json
import time
from pathlib import Path

import pytest

from idfra.blocks import BlockSet, BlockType, Shape, load_blockset, parse_blockset
from idfra.plan import parse_plan
from idfra.sim.executor import execute_plan


def _plan(*blocks: dict):
    return parse_plan(list(blocks), source="test")


def _cuboid(x, y, z, *, px=0.0, py=0.0, pz=None, yaw=0.0):
    position = {"x": px, "y": py} if pz is None else {"x": px, "y": py, "z": pz}
    return {
        "shape": "cuboid",
        "dimensions": {"x": x, "y": y, "z": z},
        "position": position,
        "yaw": yaw,
    }


HOUSE = load_blockset("house")


def _only_block(result):
    assert len(result.blocks) == 1
    return result.blocks[0]


def test_a_single_cube_lands_within_two_millimetres():
    result = execute_plan(_plan(_cuboid(25, 25, 25, px=20, py=-10)), HOUSE, seed=1, record=False)
    block = _only_block(result)
    assert result.success, result.events
    assert block.error_mm < 2.0
    assert block.orientation_error_rad < 0.05


@pytest.mark.parametrize("yaw", [45.0, -30.0])
def test_odd_yaws_are_placed(yaw):
    result = execute_plan(_plan(_cuboid(90, 70, 20, yaw=yaw)), HOUSE, seed=4, record=False)
    assert result.success, result.events
    assert _only_block(result).orientation_error_rad < 0.05


def test_a_cylinder_on_a_slab_is_built():
    plan = _plan(
        _cuboid(200, 100, 20, yaw=15.0),
        {
            "shape": "cylinder",
            "dimensions": {"radius": 20, "height": 40},
            "position": {"x": 40, "y": 0},
        },
    )
    result = execute_plan(plan, load_blockset("jungle"), seed=5, record=False)
    assert result.success, result.events
    assert all(b.error_mm < 3.0 for b in result.blocks)


def test_an_unreachable_target_fails_fast_with_an_event():
    start = time.perf_counter()
    result = execute_plan(_plan(_cuboid(25, 25, 25, px=900, py=0)), HOUSE, seed=6, record=False)
    assert time.perf_counter() - start < 20.0
    assert not result.success
    assert any(e.type == "ik_failed" for e in result.events)
    assert not result.blocks[0].ok


def test_missing_blocks_are_reported_and_not_built():
    cubes = [_cuboid(25, 25, 25, px=-60 + 30 * i, py=0) for i in range(5)]
    result = execute_plan(_plan(*cubes), HOUSE, seed=7, record=False)
    assert result.missing_blocks == ["25x25x25-cuboid_5"]
    assert result.blocks[4].missing and result.blocks[4].instance is None
    assert result.blocks_correct == 4 and not result.success


def test_keyframes_and_views_are_written(tmp_path):
    result = execute_plan(_plan(_cuboid(25, 25, 50)), HOUSE, seed=8, out_dir=tmp_path)
    assert len(result.keyframes) == 2  # after the block, and the final frame
    written = sorted((tmp_path / "keyframes").glob("*.png"))
    assert [k.path for k in result.keyframes] == written
    assert [(k.kind, k.block_index) for k in result.keyframes] == [
        ("placement", 0),
        ("final", None),
    ]
    assert [p.name for p in written] == ["00_block00.png", "01_final.png"]
    assert set(result.views) == {"diagonal", "front", "side"}
    assert all(Path(p) == tmp_path / f"final_{v}.png" for v, p in result.views.items())
    assert all(Path(p).is_file() for p in result.views.values())
    assert written[-1].read_bytes() == Path(result.views["diagonal"]).read_bytes()
    assert result.gif is None and not (tmp_path / "execution.gif").exists()


def test_a_tiny_custom_blockset_is_enough():
    blockset = BlockSet("tiny", (BlockType("c", Shape.CUBOID, (30.0, 20.0, 10.0), 1),))
    # lying as it spawns: standing it on its 20 x 10 end takes turns that fail for so small
    # a block, and the last lowering would put the arm into the table (``no_clear_path``)
    result = execute_plan(_plan(_cuboid(30, 20, 10, yaw=90.0)), blockset, seed=9, record=False)
    assert result.success, result.events
    json.dumps(result.to_json())


def test_more_blocks_than_the_table_holds_is_a_failed_build_not_a_crash():
    cubes = parse_blockset(
        {
            "cube": {
                "dimensions": {"x": 25, "y": 25, "z": 25},
                "shape": "cuboid",
                "number_available": 200,
            }
        },
        name="many",
        source="test",
    )
    plan = parse_plan(
        [
            {
                "shape": "cuboid",
                "dimensions": {"x": 25, "y": 25, "z": 25},
                "position": {"x": -90 + 30 * (i % 7), "y": -90 + 30 * ((i // 7) % 7)},
            }
            for i in range(150)
        ],
        source="test",
    )
    result = execute_plan(plan, cubes, seed=0, record=False)
    assert not result.success and result.blocks_correct == 0 and result.blocks_total == 150
    assert [e.type for e in result.events] == ["spawn_failed"]
