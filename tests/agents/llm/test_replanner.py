"""The LLM Replanner: replan, order and position in one conversation, with the z snap.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

import json

from idfra.agents.base import (
    Feedback,
)
from idfra.agents.llm import llm_agents
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    block,
    giraffe,
    record,
    texts,
)


def test_replanner_three_stages_share_one_conversation_and_snap_a_3mm_gap(fake_openai, client, ctx):
    answer = giraffe(True)
    answer[4]["position"]["z"] = 63.0  # the torso hovers 3 mm above the legs
    fake_openai.push("new plan: legs, torso, neck, head", "order: legs, torso, neck, head")
    fake_openai.push("checks first\n```json\n" + json.dumps({"blocks": answer}) + "\n```")
    feedback = Feedback(resemblance="a table", suggestions=["make the neck longer"])
    history = [record(0, parse_plan(giraffe(True), source="t"), feedback=feedback)]
    replanner = llm_agents(client).replanner
    plan = replanner.replan(ctx, history)

    requests = fake_openai.requests
    assert [r["temperature"] for r in requests] == [0.5, 0.5, 0.25]
    assert requests[1]["messages"][: len(requests[0]["messages"])] == requests[0]["messages"]
    assert requests[2]["messages"][: len(requests[1]["messages"])] == requests[1]["messages"]
    assert requests[2]["messages"][-2]["content"] == "order: legs, torso, neck, head"
    first = texts(requests[0])
    assert '"iteration": 0' in first and "make the neck longer" in first
    assert [b.position.z for b in plan.blocks] == [25, 25, 25, 25, 60, 95, 132.5]
    snap = replanner.extras_for(1)["snap"]
    assert snap["enabled"] is True
    assert [(c["step"], c["z_from"], c["z_to"]) for c in snap["changed"]] == [(5, 63.0, 60.0)]
    # the blocks above the torso were right for a torso at 63: they come down with it
    assert snap["kept"] == []


def test_replanner_without_snap_keeps_the_models_z(fake_openai, client, ctx):
    answer = giraffe(True)
    answer[4]["position"]["z"] = 63.0
    fake_openai.push("plan", "order", json.dumps(answer))
    history = [record(0, parse_plan(giraffe(True), source="t"))]
    replanner = llm_agents(client, snap=False).replanner
    plan = replanner.replan(ctx, history)
    assert plan.blocks[4].position.z == 63.0
    snap = replanner.extras_for(1)["snap"]
    assert snap["enabled"] is False and snap["changed"] == []
    assert snap["kept"][0]["step"] == 5 and snap["kept"][0]["gap_mm"] == 3.0


def test_replanner_request_carries_the_relevant_lessons_under_budget(
    fake_openai, client, ctx, tmp_path
):
    from idfra.lessons import LESSONS_TOKEN_BUDGET, LessonStore, observe
    from idfra.lessons.prompt import LESSONS_HEADING, estimate_tokens
    from tests.agents.builds import outcome

    plan = parse_plan(giraffe(True), source="t")
    store = LessonStore(tmp_path / "lessons.sqlite")
    fell = outcome(5, "neck_column", (32.5, 0, 95), (60, 0, 12.5), turned_rad=1.5)
    for iteration in range(2):
        store.record(observe(plan, ctx.blockset, run="r", iteration=iteration, outcomes=[fell]))
    for k in range(60):  # many more lessons than fit the budget
        store.record(
            observe(
                parse_plan([block(f"b{k}", (25, 25, 25), 0, 0, None)], source="t"),
                ctx.blockset,
                run="r",
                iteration=k,
                drifts_mm=[20.0 + k],
                outcomes=[outcome(0, f"b{k}", (0, 0, 12.5), (30 + k, 0, 12.5))],
            )
        )
    fake_openai.push("new plan", "order")
    fake_openai.push("```json\n" + json.dumps({"blocks": giraffe(True)}) + "\n```")
    history = [record(0, plan, feedback=Feedback(suggestions=["longer neck"]))]
    llm_agents(client, lessons=store).replanner.replan(ctx, history)
    first = texts(fake_openai.requests[0])
    assert LESSONS_HEADING in first
    section = first[first.index(LESSONS_HEADING) :].split("\n\n")[0]
    assert "- (2x) a 25x25x50 column standing on a 70x90x20 slab toppled" in section
    assert estimate_tokens(section) <= LESSONS_TOKEN_BUDGET
    assert section.count("\n- ") < 60  # the budget cut the list


def test_replanner_without_lessons_sends_no_lessons_section(fake_openai, client, ctx):
    from idfra.lessons.prompt import LESSONS_HEADING

    fake_openai.push("new plan", "order")
    fake_openai.push("```json\n" + json.dumps({"blocks": giraffe(True)}) + "\n```")
    history = [record(0, parse_plan(giraffe(True), source="t"))]
    llm_agents(client).replanner.replan(ctx, history)
    assert LESSONS_HEADING not in texts(fake_openai.requests[0])


def test_replanner_puts_a_block_under_an_earlier_one_ahead_of_it(fake_openai, client, ctx):
    arch = [
        block("left", (25, 25, 50), -37.5, 0, 25),
        block("right", (25, 25, 50), 37.5, 0, 25),
        block("lintel", (100, 25, 25), 0, 0, 62.5),
        block("infill", (25, 25, 50), 0, 0, 25),
    ]
    fake_openai.push("plan", "order", json.dumps(arch))
    replanner = llm_agents(client).replanner
    plan = replanner.replan(ctx, [record(0, parse_plan(giraffe(True), source="t"))])
    assert [b.name for b in plan.blocks] == ["left", "right", "infill", "lintel"]
    assert replanner.extras_for(1)["reachable_order"] == [0, 1, 3, 2]
    # a plan reachable as answered keeps its order and records none
    fake_openai.push("plan", "order", json.dumps(giraffe(True)))
    kept = replanner.replan(ctx, [record(1, parse_plan(giraffe(True), source="t"))])
    assert [b.name for b in kept.blocks] == [b["name"] for b in giraffe(True)]
    assert "reachable_order" not in replanner.extras_for(2)
