"""The offline Replanner: repairs from feedback, never worse than its input."""

from __future__ import annotations

from idfra.agents.base import Context, IterationRecord
from idfra.agents.offline import OfflineJudge, OfflineReplanner, score_check, score_record
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import AssemblyPlan, parse_plan
from tests.agents.builds import build_of, outcome
from tests.plans import cuboid

HOUSE = load_blockset("house")
CTX = Context(target="house", blockset=HOUSE)


def defective_house() -> AssemblyPlan:
    """A roof floating 15 mm above its walls and a chimney hanging off the roof's edge."""
    corners = [(-1, -1), (1, -1), (-1, 1), (1, 1)]
    blocks = [
        cuboid(sx * 32.5, sy * 22.5, None, (25, 25, 50), name=f"wall {k + 1}")
        for k, (sx, sy) in enumerate(corners)
    ]
    blocks += [
        cuboid(0, 0, 75, (90, 70, 20), name="roof"),
        cuboid(52, 0, None, (25, 25, 25), name="chimney"),
    ]
    return parse_plan({"target": "house", "blocks": blocks}, source="test")


def iterate(plan: AssemblyPlan, history: list[IterationRecord], build=None) -> IterationRecord:
    record = IterationRecord(
        index=len(history), plan=plan, check=check_plan(plan, HOUSE).report, build=build
    )
    record.feedback = OfflineJudge().judge(CTX, record)
    history.append(record)
    return record


def test_defective_plan_is_repaired_within_three_iterations():
    replanner = OfflineReplanner()
    history: list[IterationRecord] = []
    plan = defective_house()
    first = iterate(plan, history)
    assert not first.check.ok
    for _ in range(3):
        plan = replanner.replan(CTX, history)
        record = iterate(plan, history)
        if record.check.ok and record.check.stable_in_order:
            break
    assert history[-1].check.ok and history[-1].check.stable_in_order
    assert len(history) <= 4
    assert [b.name for b in history[-1].plan.blocks].count("chimney") <= 1


def test_missing_blocks_are_substituted_or_dropped():
    blocks = [cuboid(-60 + 30 * k, 0, None, (25, 25, 25), name=f"cube {k + 1}") for k in range(5)]
    blocks.append(cuboid(0, 60, None, (33, 33, 33), name="odd box"))
    plan = parse_plan({"blocks": blocks}, source="test")
    history: list[IterationRecord] = []
    iterate(plan, history)
    repaired = OfflineReplanner().replan(CTX, history)
    report = check_plan(repaired, HOUSE).report
    assert report.missing_blocks == [] and report.ok
    assert len(repaired.blocks) == 6  # the odd box became a block that exists


def test_replan_never_scores_worse_than_its_input():
    good = parse_plan({"blocks": [cuboid(0, 0, None, (90, 70, 20), name="slab")]}, source="t")
    history: list[IterationRecord] = []
    record = iterate(good, history)
    replanned = OfflineReplanner().replan(CTX, history)
    assert replanned.to_json()["blocks"] == good.to_json()["blocks"]
    assert score_check(check_plan(replanned, HOUSE).report) >= score_record(record, predict=True)


def test_a_block_the_robot_knocked_is_moved_or_dropped():
    blocks = [
        cuboid(0, 0, None, (25, 25, 50), name="post"),
        cuboid(26, 0, None, (25, 25, 50), name="close post"),
    ]
    plan = parse_plan({"blocks": blocks}, source="test")
    build = build_of(
        outcome(0, "post", (0, 0, 25), (0, 0, 25.1), instance="a"),
        outcome(1, "close post", (26, 0, 25), (40, 0, 10), turned_rad=1.4, instance="b"),
    )
    history: list[IterationRecord] = []
    iterate(plan, history, build)
    repaired = OfflineReplanner().replan(CTX, history)
    assert repaired.to_json()["blocks"] != plan.to_json()["blocks"]
    assert check_plan(repaired, HOUSE).report.ok
    if len(repaired.blocks) == 2:  # moved clear rather than dropped
        gap = abs(repaired.blocks[1].position.x - repaired.blocks[0].position.x) - 25
        assert gap >= 5


def test_an_unreachable_infill_is_built_in_the_reachable_order():
    printed = load_blockset("printed")
    blocks = [
        cuboid(-37.5, 0, 25, (25, 25, 50), name="left"),
        cuboid(37.5, 0, 25, (25, 25, 50), name="right"),
        cuboid(0, 0, 62.5, (100, 25, 25), name="lintel"),
        cuboid(0, 0, 25, (25, 25, 50), name="infill"),
    ]
    plan = parse_plan({"target": "arch", "blocks": blocks}, source="test")
    report = check_plan(plan, printed).report
    record = IterationRecord(index=0, plan=plan, check=report, build=None)
    ctx = Context(target="arch", blockset=printed)
    record.feedback = OfflineJudge().judge(ctx, record)
    assert any(
        s.startswith(
            "reorder step 4 (infill): unreachable in the planned order (steps in a "
            "reachable order: 1, 2, 4, 3)"
        )
        for s in record.feedback.suggestions
    )
    repaired = OfflineReplanner().replan(ctx, [record])
    assert [b.name for b in repaired.blocks] == ["left", "right", "infill", "lintel"]
    assert check_plan(repaired, printed).report.ok
