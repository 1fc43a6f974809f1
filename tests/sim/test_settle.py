from dataclasses import replace

import pytest
from tests.plans import cuboid, plan

from idfra.config import PHYSICS
from idfra.physics import StabilityWorld, check_stability
from idfra.sim.settle import drift_within


def _tower(shift_mm: float):
    """Five 25 x 25 x 50 columns, each shifted ``shift_mm`` in x from the one below."""
    return plan(*[cuboid(i * shift_mm, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)])


def _stair(shift_mm: float):
    return plan(*[cuboid(i * shift_mm, 0, 12.5 + 25 * i, (50, 25, 25)) for i in range(4)])


def _beam(offset_mm: float):
    return plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(offset_mm, 0, 62.5, (100, 25, 25)))


def test_slowly_toppling_tower_is_not_called_stable():
    # 0.1 mm past the rigid boundary (5 mm): creeps for the first quarter second, falls
    # after more than a second
    result = check_stability(_tower(5.1))
    assert not result.stable
    assert result.max_displacement_mm > 100


def test_rocking_stair_that_falls_later_is_not_called_stable():
    # 0.1 mm past the rigid boundary (12.5 mm): rocks for a second before it goes
    assert not check_stability(_stair(12.6)).stable


@pytest.mark.parametrize(
    ("build", "inside", "outside"),
    [(_tower, 4.7, 5.2), (_stair, 12.3, 12.7), (_beam, 12.3, 12.6)],
    ids=["tower", "stair", "overhang"],
)
def test_verdict_matches_a_long_run_on_both_sides_of_the_boundary(build, inside, outside):
    long_run = replace(PHYSICS, settle_seconds=4.0, rest_min_seconds=4.0)
    for shift, expected in ((inside, True), (outside, False)):
        blocks = build(shift)
        assert check_stability(blocks).stable is expected
        assert check_stability(blocks, long_run).stable is expected


def test_resting_stack_stops_early():
    result = check_stability(_tower(0.0))
    assert result.stable and result.sim_seconds < 0.6 * PHYSICS.settle_seconds


def test_drift_is_measured_in_position_and_turn():
    still = [((0.0, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]
    moved = [((0.0001, 0.0, 0.0), (0.0, 0.0, 0.0, 1.0))]
    turned = [((0.0, 0.0, 0.0), (0.0, 0.0, 0.0017, 0.9999986))]
    assert drift_within(still, still, 0.05, 0.001)
    assert not drift_within(still, moved, 0.05, 0.001)
    assert not drift_within(still, turned, 0.05, 0.001)


def test_stop_callback_ends_settling_at_the_first_fall():
    with StabilityWorld() as world:
        for block in _beam(30).blocks:
            world.add(block)
        early = world.settle(stop_when_unstable=True)
    assert not early.stable and early.sim_seconds < 1.0
