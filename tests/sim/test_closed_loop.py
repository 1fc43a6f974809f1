"""Closed-loop placement: a block seen off its target is re-gripped and placed again."""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import pytest
from tests.plans import cuboid, plan

from idfra.blocks import load_blockset
from idfra.config import PLACE_CORRECT_MAX_TRIES
from idfra.sim.executor import Build, BuildOptions
from idfra.sim.tasks import tasks_from_plan

BAR = plan(cuboid(0, 0, None, (100, 25, 25), name="bar"))  # lying, 100 mm along x


def _build(open_loop: bool, glitched: Callable[[int], bool]) -> tuple[list[str], bool, float]:
    """Build one bar while the camera reads it 12 mm off along its length in the readings
    whose count ``glitched`` names (true in the others): event types, success, its error."""
    tasks, missing = tasks_from_plan(BAR, load_blockset("printed"))
    build = Build(tasks, 0, options=BuildOptions(open_loop=open_loop))
    readings = [0]

    def camera(body: int) -> np.ndarray:
        pose = build.world.pose(body).copy()
        if glitched(readings[0]):
            pose[:3, 3] += 0.012 * pose[:3, 0]  # along its length: the cup still seals
        readings[0] += 1
        return pose

    build.arm.perceive = camera
    try:
        result = build.run(missing)
    finally:
        build.close()
    error = result.blocks[0].error_mm
    assert error is not None
    return [e.type for e in result.events], result.success, error


@pytest.mark.slow
def test_a_block_seen_off_is_placed_again_and_open_loop_leaves_it():
    # a pick reads the pose three times: the face check, the grasp yaw and the grasp itself
    first_pick = lambda k: k < 3  # noqa: E731
    events, success, error = _build(open_loop=False, glitched=first_pick)
    assert events == ["correction"] and success and error < 3.0
    events, success, error = _build(open_loop=True, glitched=first_pick)
    assert events == [] and not success and 10.0 < error < 14.0


@pytest.mark.slow
def test_corrections_are_bounded_per_block():
    # every pick's three readings off, every look at the placed bar true: always seen off
    events, success, _ = _build(open_loop=False, glitched=lambda k: k % 4 < 3)
    assert events == ["correction"] * PLACE_CORRECT_MAX_TRIES and not success


def _build_with_one_lost_vacuum(open_loop: bool) -> tuple[list[str], bool]:
    """Build one bar while the cup loses its vacuum once, the first time it carries the bar
    10 cm above the table: event types, success."""
    tasks, missing = tasks_from_plan(BAR, load_blockset("printed"))
    build = Build(tasks, 0, options=BuildOptions(open_loop=open_loop))
    suction, lost = build.arm.suction, [False]

    def vacuum(_steps: int) -> None:
        if not lost[0] and suction.held is not None and build.arm.robot.tip_pose()[2, 3] > 0.1:
            lost[0] = True
            suction.dropped = "vacuum lost"
            suction.release()

    build.world.add_step_hook(1, vacuum)
    try:
        result = build.run(missing)
    finally:
        build.close()
    assert lost[0]
    return [e.type for e in result.events], result.success


@pytest.mark.slow
def test_a_dropped_block_is_read_where_it_fell_and_built_again():
    events, success = _build_with_one_lost_vacuum(open_loop=False)
    assert events == ["dropped", "correction"] and success
    events, success = _build_with_one_lost_vacuum(open_loop=True)
    assert events == ["dropped"] and not success


@pytest.mark.slow
def test_under_noise_the_placed_block_is_known_by_every_read_of_it():
    tasks, missing = tasks_from_plan(BAR, load_blockset("printed"))
    build = Build(tasks, 0, options=BuildOptions(pose_noise_mm=4.0))
    try:
        result = build.run(missing)
        belief = build.arm.belief
        assert belief is not None
        # the face check, the grasp yaw and the grasp were held by; the check after placing
        assert (build.arm.held_reads, belief.reads(build.bodies[0]), belief.restarts) == (3, 4, 0)
    finally:
        build.close()
    assert result.events == [] and result.success
    open_loop = Build(tasks, 0, options=BuildOptions(pose_noise_mm=4.0, open_loop=True))
    open_loop.close()
    assert open_loop.arm.belief is None
