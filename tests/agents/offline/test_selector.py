"""The offline Selector: the best physical score, ties to the later iteration."""

from __future__ import annotations

from idfra.agents.base import BuildSummary, Context, IterationRecord
from idfra.agents.offline import OfflineSelector
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import parse_plan
from tests.plans import cuboid

GIRAFFE = load_blockset("giraffe")
CTX = Context(target="giraffe", blockset=GIRAFFE)


def record(index: int, blocks: list[dict], success: bool | None = None) -> IterationRecord:
    plan = parse_plan({"blocks": blocks}, source="test")
    build = None
    if success is not None:
        build = BuildSummary(success=success, blocks_correct=0, blocks_total=len(blocks))
    return IterationRecord(
        index=index, plan=plan, check=check_plan(plan, GIRAFFE).report, build=build
    )


def cubes(n: int) -> list[dict]:
    return [cuboid(-90 + 30 * k, 0, None, (25, 25, 25), name=f"cube {k + 1}") for k in range(n)]


def test_missing_blocks_lose_to_fewer_blocks():
    history = [record(0, cubes(3), True), record(1, cubes(7), True)]
    selection = OfflineSelector().select(CTX, history)
    assert selection.iteration == 0
    assert selection.bracket[0]["iteration"] == 0
    assert "iteration 0" in selection.reason


def test_robot_success_then_blocks_used_then_later_iteration():
    history = [
        record(0, cubes(5), False),
        record(1, cubes(4), True),
        record(2, cubes(3), True),
        record(3, cubes(4), True),
    ]
    selection = OfflineSelector().select(CTX, history)
    assert selection.iteration == 3  # ties with 1 on every count: the later wins
    assert [row["iteration"] for row in selection.bracket] == [3, 1, 2, 0]


def test_stable_beats_unstable():
    falling = [cuboid(0, 0, None, (25, 25, 25)), cuboid(30, 0, 25, (25, 25, 25), name="hanging")]
    history = [record(0, cubes(1), True), record(1, falling, True)]
    assert OfflineSelector().select(CTX, history).iteration == 0


def _stacked(offset_mm: float) -> list[dict]:
    return [cuboid(0, 0, None, (25, 25, 25)), cuboid(offset_mm, 0, None, (25, 25, 25))]


def measured(index: int, blocks: list[dict]) -> IterationRecord:
    plan = parse_plan({"blocks": blocks}, source="test")
    build = BuildSummary(success=True, blocks_correct=len(blocks), blocks_total=len(blocks))
    check = check_plan(plan, GIRAFFE, margins=True).report
    return IterationRecord(index=index, plan=plan, check=check, build=build)


def test_a_margin_below_the_placement_error_loses_to_a_larger_one():
    # the top cube 1.45 mm from the edge (margin 1.4) against one centred (12.5)
    robust, fragile = measured(0, _stacked(0.0)), measured(1, _stacked(11.05))
    assert fragile.check.placement_margin_mm == 1.4
    selection = OfflineSelector().select(CTX, [robust, fragile])
    assert selection.iteration == 0
    assert [row["margin_mm"] for row in selection.bracket] == [2.0, 1.4]
    assert "placement margin 2.0 mm" in selection.reason


def test_margins_beyond_the_placement_error_do_not_rank():
    # both margins (12.5 and 1.4) cover a 1 mm error: the later iteration wins as before
    robust, fragile = measured(0, _stacked(0.0)), measured(1, _stacked(11.05))
    ctx = Context(target="giraffe", blockset=GIRAFFE, placement_error_mm=1.0)
    selection = OfflineSelector().select(ctx, [robust, fragile])
    assert selection.iteration == 1
    assert [row["margin_mm"] for row in selection.bracket] == [1.0, 1.0]
