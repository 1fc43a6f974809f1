"""The LLM Judge: keyframes, missing blocks, no semantic names, image-only mode.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

import json
from dataclasses import replace

from idfra.agents.base import IterationRecord
from idfra.agents.llm import LLMJudge, llm_agents
from idfra.agents.llm.judge import build_facts_text
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    SEMANTIC,
    block,
    built,
    plan_with_missing,
    record,
    texts,
)
from tests.agents.offline.blocksets import cuboids
from tests.fake_openai_server import image_urls
from tests.plans import cuboid


def test_judge_sees_keyframes_missing_blocks_and_no_semantic_names(fake_openai, client, ctx):
    plan = plan_with_missing()
    build = built(ctx.work_dir, plan, placements=12, finals=2)
    fake_openai.push(
        json.dumps(
            {
                "unavailable_blocks": "one cube too many",
                "missing_block_impact": "none",
                "resemblance": "legs and neck",
                "suggestions": "- add a tail\n- lower the head",
                "confidence": "high",
            }
        )
    )
    feedback = llm_agents(client).judge.judge(ctx, record(3, plan, build=build))

    request = fake_openai.requests[0]
    assert request["temperature"] == 0.4
    assert len(image_urls(request)) >= 2
    assert all(url.startswith("data:image/png;base64,") for url in image_urls(request))
    text = texts(request)
    assert "25x25x25-cuboid_7: plan step 13" in text
    serialized = json.dumps(request)
    for name in [*SEMANTIC, "pebble_0"]:
        assert name not in serialized
    assert "Measured facts" in text and "Moved or fell: step 6" in text
    assert "knocked over at step 11 (t = 12.5 s): step 11 tipped" in text
    assert feedback.suggestions == ["add a tail", "lower the head"]
    assert feedback.model_extra == {"confidence": "high"}


def test_judge_samples_keyframes_evenly_keeping_the_last_placement_and_the_finals(
    fake_openai, client, ctx
):
    plan = plan_with_missing()
    build = built(ctx.work_dir, plan, placements=12, finals=3)
    judge = LLMJudge(client, max_keyframes=4)
    messages = judge.messages(ctx, record(3, plan, build=build))
    labels = [p["text"] for p in messages[1]["content"][1:] if p["type"] == "text"]
    assert len(labels) == 7
    assert labels[0] == "After placement 1 of 12 (plan step 1):"
    assert labels[3] == "After placement 12 of 12 (plan step 12):"
    assert labels[4:] == [f"Final view {i} of 3, the finished build:" for i in (1, 2, 3)]
    assert sum(1 for p in messages[1]["content"] if p["type"] == "image_url") == 7


def test_judge_without_build_facts_is_image_only(fake_openai, client, ctx):
    plan = plan_with_missing()
    build = built(ctx.work_dir, plan, placements=12, finals=2)
    fake_openai.push('{"resemblance": "a table", "suggestions": []}')
    llm_agents(client, build_facts=False).judge.judge(ctx, record(0, plan, build=build))
    text = texts(fake_openai.requests[0])
    assert "Measured facts" not in text and "Moved or fell" not in text
    assert "25x25x25-cuboid_7" in text
    assert len(image_urls(fake_openai.requests[0])) == 10


def test_build_facts_carry_the_unreachable_steps_and_the_suggested_order():
    arch = parse_plan(
        [
            block("left", (25, 25, 50), -37.5, 0, 25),
            block("right", (25, 25, 50), 37.5, 0, 25),
            block("lintel", (100, 25, 25), 0, 0, 62.5),
            block("infill", (25, 25, 50), 0, 0, 25),
        ],
        source="t",
    )
    report = check_plan(arch, load_blockset("printed"), stability="statics").report
    text = build_facts_text(IterationRecord(index=0, plan=arch, check=report, build=None))
    assert (
        "- Reachability check: steps 4 cannot be lowered straight down in the planned order "
        "(a block placed earlier stands in their way); the steps in the order 1, 2, 4, 3 are "
        "reachable and stand at every step."
    ) in text.splitlines()
    reachable = check_plan(
        arch.model_copy(update={"blocks": [arch.blocks[k] for k in (0, 1, 3, 2)]}),
        load_blockset("printed"),
        stability="statics",
    ).report
    assert "Reachability" not in build_facts_text(
        IterationRecord(index=0, plan=arch, check=reachable, build=None)
    )


def _checked_record(offset_mm: float) -> IterationRecord:
    from idfra.check import check_plan
    from idfra.plan import parse_plan
    from tests.plans import cuboid

    blocks = [cuboid(k * offset_mm, 0, None, (25, 25, 25), name=f"c{k}") for k in range(4)]
    plan = parse_plan({"blocks": blocks}, source="t")
    check = check_plan(plan, load_blockset("giraffe"), stability="statics", margins=True)
    return IterationRecord(index=0, plan=plan, check=check.report, build=None)


def test_judge_is_told_which_joint_opens(fake_openai, client, ctx):
    fake_openai.push('{"resemblance": "a tower", "suggestions": []}')
    llm_agents(client).judge.judge(ctx, _checked_record(6.5))
    text = texts(fake_openai.requests[0])
    assert (
        "Statics of the plan (rigid blocks with friction): it cannot stand: "
        "steps 2\u20134 tip off step 1 towards +x." in text
    )


def test_judge_is_told_the_margins_against_the_placement_error(fake_openai, client, ctx):
    fake_openai.push('{"resemblance": "a tower", "suggestions": []}', '{"suggestions": []}')
    record = _checked_record(3.05)
    tilt = record.check.tilt_margin_deg
    llm_agents(client).judge.judge(ctx, record)
    fragile = replace(ctx, placement_error_mm=12.0)
    llm_agents(client).judge.judge(fragile, record)
    first, second = (texts(r) for r in fake_openai.requests)
    expected = (
        f"it can stand; it holds on a table tilted up to {tilt:.1f}°; the most sensitive "
        "placement is step 2: misplaced by 9.4 mm it falls, "
    )
    assert expected + "more than the robot's placement error of 2 mm." in first
    assert expected + "less than the robot's placement error of 12 mm." in second


def test_build_facts_name_the_step_that_turned_in_the_check():
    blockset = cuboids(cube=(25, 25, 25, 2), post=(25, 25, 40, 1))
    blocks = [
        cuboid(0, 0, 12.5, (25, 25, 25)),
        cuboid(43, 0, 20, (25, 25, 40)),
        cuboid(18, 0, 37.5, (25, 25, 25)),  # wedges against the post, 5.2° off its pose
    ]
    plan = parse_plan({"target": "t", "blocks": blocks}, source="test")
    record = IterationRecord(
        index=0, plan=plan, check=check_plan(plan, blockset).report, build=None
    )
    line = next(x for x in build_facts_text(record).splitlines() if "Physics check" in x)
    assert line.endswith(
        "it does not stand; the largest displacement was 0.6 mm; steps 3 moved more than "
        "1 mm or turned more than 0.01 rad."
    )
