"""Build options: perception noise (off reproduces the default build), the unused blocks,
a measured layout, the cup's rating."""

from __future__ import annotations

import pytest

from idfra.blocks import load_blockset
from idfra.config import SuctionParams
from idfra.errors import InputError
from idfra.plan import parse_plan
from idfra.sim.executor import Build, BuildOptions, execute_plan, prepare_options
from idfra.sim.layout import SpawnPose
from idfra.sim.tasks import tasks_from_plan

POST_AND_CAP = [
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 50}, "position": {"x": 0, "y": 0}},
    {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25}, "position": {"x": 0, "y": 0}},
]


@pytest.fixture(scope="module")
def plan():
    return parse_plan(POST_AND_CAP, source="test")


def test_zero_noise_builds_exactly_as_the_default(plan):
    house = load_blockset("house")
    default = execute_plan(plan, house, seed=4, record=False)
    quiet = execute_plan(plan, house, seed=4, record=False, options=BuildOptions(pose_noise_mm=0.0))
    assert default.success
    assert [b.final_mm for b in quiet.blocks] == [b.final_mm for b in default.blocks]
    assert quiet.sim_seconds == default.sim_seconds


def test_pose_noise_moves_the_placements_by_about_its_size(plan):
    noisy = execute_plan(
        plan, load_blockset("house"), seed=4, record=False, options=BuildOptions(pose_noise_mm=3.0)
    )
    errors = [b.error_mm for b in noisy.blocks]
    assert all(e is not None and 0.3 < e < 15.0 for e in errors)


def test_negative_noise_is_an_input_error():
    with pytest.raises(InputError, match="pose-noise-mm"):
        BuildOptions(pose_noise_mm=-1.0)


def test_spawn_all_puts_the_whole_set_on_the_table(plan):
    house = load_blockset("house")
    tasks, _ = tasks_from_plan(plan, house)
    options = prepare_options(tasks, house, BuildOptions(spawn_all=True))
    build = Build(tasks, 0, options=options)
    try:
        assert len(build.world.blocks) == house.total_blocks
    finally:
        build.close()


def test_layout_spawns_each_block_where_it_was_measured(plan):
    printed = load_blockset("printed")
    tasks, _ = tasks_from_plan(plan, printed)
    layout = {
        "25x25x50-cuboid_1": SpawnPose(-0.15, -0.35, 0.3),
        "25x25x25-cuboid_1": SpawnPose(0.15, -0.35, 0.0),
    }
    build = Build(tasks, 0, options=BuildOptions(layout=layout))
    try:
        post = build.world.pose(build.bodies[0])
        assert post[0, 3] == pytest.approx(-0.15, abs=1e-3)
        assert post[2, 3] == pytest.approx(0.025, abs=1e-3)
    finally:
        build.close()


def test_a_cup_too_weak_for_the_block_fails_the_pick(plan):
    weak = BuildOptions(suction=SuctionParams(rated_force_n=0.1))
    result = execute_plan(plan, load_blockset("house"), seed=0, record=False, options=weak)
    assert not result.success
    picks = [e for e in result.events if e.type == "pick_failed"]
    assert picks and "weighs" in picks[0].detail
