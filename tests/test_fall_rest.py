"""A fall that ``check`` lets finish stops once it has come to rest (``sim.settle``'s
``fallen``), where the long drift window would stop it, to the report's rounding (here on
the calibrated solver throughout: ``tests/test_fall_finish.py`` covers the coarser finish)."""

import pytest

from idfra.config import FALL_REST_CHECKS, PHYSICS
from idfra.physics import StabilityWorld, check_stability
from idfra.plan import AssemblyPlan
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)
CHECK_S = PHYSICS.rest_check_seconds


def _long_window(blocks: AssemblyPlan):
    """The settle without the fall's rest rule: the drift window decides when it ends."""
    with StabilityWorld() as world:
        for block in blocks.blocks:
            world.add(block)
        return world.settle(stop_when_unstable=False)


@pytest.mark.parametrize("out_mm", [17.0, 30.0])
def test_a_fall_ends_once_it_rests_where_the_long_window_would_end_it(out_mm):
    # a cube out_mm out on a post: it tips off and lands on the table
    falling = plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(out_mm, 0, 62.5, CUBE))
    quick = check_stability(falling, finish=None)
    slow = _long_window(falling)
    assert not quick.stable and not slow.stable
    assert quick.drifts[1].displacement_mm > 20.0
    # at least two rest checks sooner, and still a whole number of them
    assert quick.sim_seconds <= slow.sim_seconds - 2 * CHECK_S + 1e-9
    assert quick.sim_seconds / CHECK_S == pytest.approx(round(quick.sim_seconds / CHECK_S))
    assert quick.sim_seconds >= FALL_REST_CHECKS * CHECK_S
    for a, b in zip(quick.drifts, slow.drifts, strict=True):
        assert a.displacement_mm == pytest.approx(b.displacement_mm, abs=1e-4)
        assert a.rotation_change_rad == pytest.approx(b.rotation_change_rad, abs=2e-6)
    assert [round(d.displacement_mm, 3) for d in quick.drifts] == [
        round(d.displacement_mm, 3) for d in slow.drifts
    ]
    assert [round(d.rotation_change_rad, 5) for d in quick.drifts] == [
        round(d.rotation_change_rad, 5) for d in slow.drifts
    ]


def test_a_plan_that_stands_settles_by_the_long_window_alone():
    standing = plan(cuboid(0, 0, 25, (25, 25, 50)), cuboid(8, 0, 62.5, CUBE))
    quick = check_stability(standing, finish=None)
    slow = _long_window(standing)
    assert quick.stable and slow.stable
    assert quick.sim_seconds == slow.sim_seconds
    assert quick.drifts == slow.drifts
