"""Spawn layouts: seeded, inside the table, outside the build area, never overlapping."""

from __future__ import annotations

import math

import numpy as np
import pytest

from idfra.blocks import Shape
from idfra.bullet import pybullet
from idfra.config import SPAWN, TABLE_CENTER_M
from idfra.sim.world import (
    BlockSpec,
    World,
    _fallback_layout,
    _spawn_ok,
    _table_polygon,
    build_area,
    fallback_spots,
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


def test_fallback_layout_puts_each_block_at_the_first_spot_of_the_scan_that_is_free():
    """The scan skips spots it knows to be refused without a footprint; the layout must be the
    one the full test alone gives: every earlier spot refused, given the blocks before it."""
    specs = [
        *JUNGLE,
        *GIRAFFE[:8],
        BlockSpec(Shape.CYLINDER, (0.06, 0.06, 0.03)),
        BlockSpec(Shape.CUBOID, (0.1, 0.02, 0.02)),
    ]
    layout = _fallback_layout(specs, SPAWN)
    table, area = _table_polygon(SPAWN), build_area()
    cx, cy = TABLE_CENTER_M
    spots = fallback_spots(SPAWN)
    order = sorted(range(len(specs)), key=lambda i: -specs[i].volume_m3)
    placed = []
    for i in order:
        x, y, yaw = layout[i]
        taken = next(k for k, (dx, dy) in enumerate(spots) if (cx + dx, cy + dy) == (x, y))
        for dx, dy in spots[:taken]:
            turn = 0.0 if abs(dy) >= abs(dx) else math.pi / 2
            shape = specs[i].upright_footprint(cx + dx, cy + dy, turn)
            assert not _spawn_ok(shape, (cx + dx, cy + dy), placed, SPAWN, 0.0, table, area)
        placed.append((specs[i].upright_footprint(x, y, yaw), (x, y)))
    _assert_valid(specs, layout)


def test_spawned_blocks_rest_on_the_table_at_half_height():
    with World() as world:
        bodies, _ = world.spawn_upright(JUNGLE, np.random.default_rng(0))
        world.settle(max_seconds=0.5)
        for body, spec in zip(bodies, JUNGLE, strict=True):
            assert abs(world.pose(body)[2, 3] - spec.extents_m[2] / 2) < 1e-3


def test_posts_under_a_slab_do_not_creep_while_kept_awake():
    """Four posts pressed between table and slab once yawed ~0.1 rad in 20 s (solver drift)."""
    from idfra.bullet import pybullet

    post = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.05))
    slab = BlockSpec(Shape.CUBOID, (0.09, 0.07, 0.02))
    with World() as world:
        bodies = [
            world.add_block(post, (x, -0.5 + y, 0.025), np.eye(3))
            for x in (0.0325, -0.0325)
            for y in (0.0225, -0.0225)
        ]
        bodies.append(world.add_block(slab, (0.0, -0.5, 0.061), np.eye(3)))
        world.step(240)
        before = [world.pose(b) for b in bodies]
        for _ in range(10):  # the robot working nearby keeps the stack awake
            for b in bodies:
                pybullet.changeDynamics(
                    b,
                    -1,
                    activationState=pybullet.ACTIVATION_STATE_WAKE_UP,
                    physicsClientId=world.cid,
                )
            world.step(480)
        for b, pose in zip(bodies, before, strict=True):
            now = world.pose(b)
            cos = (np.trace(pose[:3, :3].T @ now[:3, :3]) - 1) / 2
            assert np.arccos(np.clip(cos, -1, 1)) < 0.01
            assert np.linalg.norm(now[:3, 3] - pose[:3, 3]) < 5e-4


CUBE = BlockSpec(Shape.CUBOID, (0.025, 0.025, 0.025))


def _speed(world: World, body: int) -> float:
    linear, angular = pybullet.getBaseVelocity(body, physicsClientId=world.cid)
    return float(np.abs([*linear, *angular]).max())


def test_a_settle_that_ends_at_rest_puts_the_blocks_to_sleep_until_something_touches_them():
    with World() as world:
        spot = (0.2, -0.3)
        below = world.add_block(CUBE, (*spot, 0.0125), np.eye(3))
        world.settle(max_seconds=0.1)  # too short to be found at rest: it stays awake
        world.step(1)
        assert _speed(world, below) > 0.0
        assert world.settle() < 0.3  # at rest after the minimum time
        world.step(2)  # Bullet sorts its islands at the end of a step
        assert _speed(world, below) == 0.0  # asleep: the solver no longer moves it
        above = world.add_block(CUBE, (*spot, 0.0375 + 0.002), np.eye(3))
        world.step(24)  # the block above lands on it and wakes it
        assert _speed(world, below) > 0.0
        world.settle()
        assert world.pose(above)[2, 3] == pytest.approx(0.0375, abs=1e-4)
