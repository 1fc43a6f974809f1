"""A fall that ``check`` lets finish is stepped on with ``FALL_FINISH``'s coarser solver once a
block has left tolerance: the same verdict, rest positions within a millimetre, and the world
(and the pool's next one) back on the calibrated solver afterwards."""

from dataclasses import replace

import pytest

from idfra.config import FALL_FINISH, FALL_REST_DRIFT_MM, FALL_REST_DRIFT_RAD, PHYSICS, FallFinish
from idfra.physics import StabilityResult, StabilityWorld, check_stability
from idfra.plan import AssemblyPlan
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)
POST = (25, 25, 50)
FALLS = plan(cuboid(0, 0, 25, POST), cuboid(17, 0, 62.5, CUBE))  # the cube tips off the post
STANDS = plan(cuboid(0, 0, 25, POST), cuboid(8, 0, 62.5, CUBE))
CALIBRATED = (PHYSICS.dt, PHYSICS.solver_iterations)
COARSE = (FALL_FINISH.dt, FALL_FINISH.solver_iterations)
STEPS_PER_CHECK = round(PHYSICS.rest_check_seconds / PHYSICS.dt)


class _Recording(StabilityWorld):
    """Records the solver (time step, passes) every batch of steps ran with."""

    def __init__(self) -> None:
        super().__init__()
        self.solvers: list[tuple[float, int]] = []

    def _step(self, n: int) -> None:
        engine = self.client.getPhysicsEngineParameters()
        self.solvers.append((engine["fixedTimeStep"], engine["numSolverIterations"]))
        super()._step(n)


def _settle(
    blocks: AssemblyPlan, finish: FallFinish | None, **options: float
) -> tuple[StabilityResult, list[tuple[float, int]], tuple[float, int]]:
    """The settle ``check`` runs; the solvers stepped with, and the world's solver after."""
    with _Recording() as world:
        for block in blocks.blocks:
            world.add(block)
        result = world.settle(
            stop_when_unstable=False, end_fall_at_rest=True, finish=finish, **options
        )
        engine = world.client.getPhysicsEngineParameters()
        return result, world.solvers, (engine["fixedTimeStep"], engine["numSolverIterations"])


def test_a_decided_fall_is_finished_by_the_coarser_solver_and_lands_within_a_millimetre():
    fine, fine_solvers, _ = _settle(FALLS, None)
    coarse, solvers, after = _settle(FALLS, FALL_FINISH)
    # the calibrated solver until the first rest check sees the cube out, then the finish's
    assert solvers[0] == CALIBRATED
    assert set(solvers[1:]) == {COARSE} and len(solvers) > 10
    assert set(fine_solvers) == {CALIBRATED}
    assert check_stability(FALLS, settle_falls=False).sim_seconds == pytest.approx(
        STEPS_PER_CHECK * PHYSICS.dt
    )
    # the same verdict; the cube lands on the table where the calibrated solver lands it
    assert not fine.stable and not coarse.stable
    assert coarse.drifts[1].displacement_mm > 20.0
    for a, b in zip(coarse.drifts, fine.drifts, strict=True):
        assert a.displacement_mm == pytest.approx(b.displacement_mm, abs=1.0)
        assert a.rotation_change_rad == pytest.approx(b.rotation_change_rad, abs=0.01)
    assert coarse.drifts != fine.drifts  # the finish did change the steps
    # the finish's looser rest bounds end the landed cube's creep sooner
    tight = replace(
        FALL_FINISH, rest_drift_mm=FALL_REST_DRIFT_MM, rest_drift_rad=FALL_REST_DRIFT_RAD
    )
    assert coarse.sim_seconds < _settle(FALLS, tight)[0].sim_seconds - 0.1
    # check_stability finishes falls so, by default
    assert check_stability(FALLS).drifts == coarse.drifts
    assert check_stability(FALLS, finish=None).drifts == fine.drifts
    # the world is set back to the calibrated solver, and so is the pool's next world
    assert after == CALIBRATED
    with StabilityWorld() as world:
        engine = world.client.getPhysicsEngineParameters()
        assert (engine["fixedTimeStep"], engine["numSolverIterations"]) == CALIBRATED


def test_the_finish_keeps_to_the_settle_time_and_leaves_a_standing_plan_alone():
    short, solvers, after = _settle(FALLS, FALL_FINISH, max_seconds=0.1)
    assert short.sim_seconds == pytest.approx(0.1)
    assert set(solvers[1:]) == {COARSE} and after == CALIBRATED
    standing, solvers, _ = _settle(STANDS, FALL_FINISH)
    assert standing.stable and set(solvers) == {CALIBRATED}
    assert standing == _settle(STANDS, None)[0]
