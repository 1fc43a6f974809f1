"""Spawn layouts: seeded, inside the table, outside the build area, never overlapping."""

from __future__ import annotations

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.config import SPAWN
from idfra.sim.world import (
    BlockSpec,
    World,
    _fallback_layout,
    _table_polygon,
    build_area,
    sample_spawn_layout,
)

GIRAFFE = (
    [BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))] * 6
    + [BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.05))] * 5
    + [BlockSpec(Shape.CUBOID, (0.09, 0.07, 0.02))]
)
JUNGLE = [
    BlockSpec(Shape.CUBOID, (0.2, 0.1, 0.02)),
    BlockSpec(Shape.CUBOID, (0.06, 0.06, 0.01)),
    BlockSpec(Shape.CUBOID, (0.06, 0.06, 0.01)),
    BlockSpec(Shape.CYLINDER, (0.04, 0.04, 0.04)),
    BlockSpec(Shape.CYLINDER, (0.04, 0.04, 0.04)),
    BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025)),
]


def _assert_valid(specs, layout):
    shapes = [s.upright_footprint(x, y, yaw) for s, (x, y, yaw) in zip(specs, layout, strict=True)]
    table, area = _table_polygon(SPAWN), build_area()
    for i, a in enumerate(shapes):
        assert table.contains(a)
        assert not a.intersects(area)
        for b in shapes[i + 1 :]:
            assert a.distance(b) >= SPAWN.footprint_gap_m - 1e-9


@pytest.mark.parametrize("specs", [GIRAFFE, JUNGLE], ids=["giraffe", "jungle"])
def test_spawns_never_overlap_and_avoid_the_build_area(specs):
    for seed in range(20):
        layout, _ = sample_spawn_layout(specs, np.random.default_rng(seed))
        _assert_valid(specs, layout)


def test_spawns_repeat_per_seed_and_differ_between_seeds():
    a, _ = sample_spawn_layout(GIRAFFE, np.random.default_rng(5))
    b, _ = sample_spawn_layout(GIRAFFE, np.random.default_rng(5))
    c, _ = sample_spawn_layout(GIRAFFE, np.random.default_rng(6))
    assert a == b
    assert a != c


def test_fallback_layout_is_valid_when_sampling_gives_up():
    layout = _fallback_layout(GIRAFFE + JUNGLE[:1], SPAWN)
    _assert_valid(GIRAFFE + JUNGLE[:1], layout)


def test_spawned_blocks_rest_on_the_table_at_half_height():
    with World() as world:
        bodies, _ = world.spawn_upright(JUNGLE, np.random.default_rng(0))
        world.settle(max_seconds=0.5)
        for body, spec in zip(bodies, JUNGLE, strict=True):
            assert abs(world.pose(body)[2, 3] - spec.extents_m[2] / 2) < 1e-3
