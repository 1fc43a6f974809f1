"""The LLM agents against a real Chat Completions server on 127.0.0.1 with scripted answers."""

from __future__ import annotations

import itertools
import json
from pathlib import Path
from typing import Any

import jinja2
import pytest
from PIL import Image

from idfra.agents.base import (
    BlockOutcome,
    BuildSummary,
    Context,
    Feedback,
    IterationRecord,
)
from idfra.agents.llm import STAGES, LLMJudge, LLMSelector, llm_agents
from idfra.agents.llm.history import format_history
from idfra.agents.llm.prompts import render_prompt
from idfra.agents.llm.snap import snap_heights
from idfra.blocks import load_blockset
from idfra.check import CheckReport
from idfra.llm import LLMClient
from idfra.plan import AssemblyPlan, parse_plan
from tests.fake_openai_server import FakeOpenAIServer, image_urls, message_texts

LEGS = [(-32.5, 22.5), (32.5, 22.5), (-32.5, -22.5), (32.5, -22.5)]
NAMES = ["front_left_leg", "front_right_leg", "rear_left_leg", "rear_right_leg"]
SEMANTIC = [*NAMES, "torso_slab", "neck_column", "head_cube", "ossicone_extra"]


def block(name: str, dims: tuple[float, float, float], x: float, y: float, z: float | None):
    position = {"x": x, "y": y, **({"z": z} if z is not None else {})}
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "color": [0.8, 0.6, 0.2, 1.0],
        "position": position,
        "yaw": 0,
    }


def giraffe(with_z: bool) -> list[dict[str, Any]]:
    z = (lambda v: v) if with_z else (lambda v: None)
    blocks = [block(n, (25, 25, 50), x, y, z(25)) for n, (x, y) in zip(NAMES, LEGS, strict=True)]
    blocks.append(block("torso_slab", (90, 70, 20), 0, 0, z(60)))
    blocks.append(block("neck_column", (25, 25, 50), 32.5, 0, z(95)))
    blocks.append(block("head_cube", (25, 25, 25), 32.5, 0, z(132.5)))
    return blocks


@pytest.fixture
def blockset():
    return load_blockset("giraffe")


@pytest.fixture
def ctx(blockset, tmp_path: Path) -> Context:
    return Context(target="giraffe", blockset=blockset, work_dir=tmp_path)


@pytest.fixture
def client(fake_openai: FakeOpenAIServer, tmp_path: Path):
    with LLMClient(
        base_url=fake_openai.url, api_key="sk-test", run_dir=tmp_path / "run", env={}
    ) as made:
        yield made


def report(missing: list[str] = (), stable: bool | None = True) -> CheckReport:
    return CheckReport(
        ok=not missing and stable is True,
        schema_ok=True,
        stable=stable,
        stable_in_order=stable,
        max_displacement_mm=0.5 if stable else 40.0,
        missing_blocks=list(missing),
        blocks=[],
    )


def png(path: Path, shade: int) -> Path:
    Image.new("RGB", (16, 16), (shade, 120, 60)).save(path)
    return path


def record(
    index: int,
    plan: AssemblyPlan,
    *,
    missing: list[str] = (),
    stable: bool | None = True,
    build: BuildSummary | None = None,
    render: Path | None = None,
    feedback: Feedback | None = None,
) -> IterationRecord:
    return IterationRecord(
        index=index,
        plan=plan,
        check=report(missing, stable),
        build=build,
        render=render,
        feedback=feedback,
    )


def texts(request: dict[str, Any]) -> str:
    return "\n".join(message_texts(request))


# --- Designer ---------------------------------------------------------------------------------
def test_designer_four_stages_in_one_conversation_give_a_plan_with_z(fake_openai, client, ctx):
    description = '{"overall": "tall", "features": ["four legs", "long neck"]}'
    fake_openai.push(
        description,
        "plan: legs, torso, neck, head",
        "order: legs first",
        json.dumps(giraffe(False)),
    )
    plan = llm_agents(client).designer.design(ctx)

    requests = fake_openai.requests
    assert len(requests) == 4
    assert [r["temperature"] for r in requests] == [0.5] * 4
    last = requests[3]["messages"]
    roles = ["system", "user", "assistant", "user", "assistant", "user", "assistant", "user"]
    assert [m["role"] for m in last] == roles
    assert last[2]["content"] == description and last[6]["content"] == "order: legs first"
    for earlier, later in itertools.pairwise(requests):
        assert later["messages"][: len(earlier["messages"])] == earlier["messages"]
    assert "number_available" in texts(requests[1]) and "lies along x" in texts(requests[1])
    assert [b.name for b in plan.blocks] == [b["name"] for b in giraffe(False)]
    assert [b.position.z for b in plan.blocks] == [25, 25, 25, 25, 60, 95, 132.5]
    assert plan.target == "giraffe"


def test_designer_sends_the_plan_parser_error_back_and_accepts_the_fix(fake_openai, client, ctx):
    broken = giraffe(False)
    del broken[2]["dimensions"]["z"]
    fake_openai.push(
        '{"features": ["legs"]}',
        "plan",
        "order",
        json.dumps({"blocks": broken}),
        "```json\n" + json.dumps(giraffe(False)) + "\n```",
    )
    plan = llm_agents(client).designer.design(ctx)
    assert len(plan.blocks) == 7
    reask = fake_openai.requests[4]
    assert reask["temperature"] == 0.5
    assert "block 2" in reask["messages"][-1]["content"]


def test_designer_keeps_any_description_without_asking_again(fake_openai, client, ctx):
    prose = "A tall animal: four legs, a body, a long neck and a small head."
    fake_openai.push(prose, "plan", "order", json.dumps(giraffe(False)))
    plan = llm_agents(client).designer.design(ctx)
    assert len(plan.blocks) == 7
    assert len(fake_openai.requests) == 4
    assert fake_openai.requests[1]["messages"][2] == {"role": "assistant", "content": prose}


def test_designer_replays_from_the_cache_on_resume(fake_openai, client, ctx, tmp_path):
    fake_openai.push('{"features": ["legs"]}', "plan", "order", json.dumps(giraffe(False)))
    first = llm_agents(client).designer.design(ctx)
    with LLMClient(
        base_url=fake_openai.url, api_key="sk-test", run_dir=tmp_path / "run", env={}
    ) as resumed:
        again = llm_agents(resumed).designer.design(ctx)
        assert resumed.usage.calls == 0 and resumed.usage.cache_hits == 4
    assert again == first


# --- Judge ------------------------------------------------------------------------------------
def built(tmp_path: Path, plan: AssemblyPlan, placements: int, finals: int) -> BuildSummary:
    """A build as the executor reports it: NN_blockII keyframes, NN_final, final_<view>."""
    frames = [png(tmp_path / f"{i:02d}_block{i:02d}.png", i * 10) for i in range(placements)]
    views = [f"{placements:02d}_final", "final_iso", "final_front"][:finals]
    frames += [png(tmp_path / f"{v}.png", 200 + i) for i, v in enumerate(views)]
    outcomes = [
        BlockOutcome(
            index=i,
            name=b.name,
            instance=f"25x25x50-cuboid_{i + 1}",
            planned_mm=(0, 0, 0),
            final_mm=(0, 0, 0),
            error_mm=3.0 if i != 5 else 41.0,
            orientation_error_rad=0.01,
            ok=i != 5,
        )
        for i, b in enumerate(plan.blocks[:placements])
    ]
    event = {"type": "knocked_over", "block": 10, "sim_time": 12.5, "detail": "neck_column tipped"}
    return BuildSummary(
        success=False,
        blocks_correct=placements - 1,
        blocks_total=placements,
        missing_blocks=["25x25x25-cuboid_7"],
        blocks=outcomes,
        events=[event],
        keyframes=frames,
    )


def plan_with_missing() -> AssemblyPlan:
    """Five loose cubes, the giraffe (one more cube), then a seventh cube: six exist."""
    pebbles = [block(f"pebble_{i}", (25, 25, 25), -95, -95 + 30 * i, 12.5) for i in range(5)]
    extra = block("ossicone_extra", (25, 25, 25), -40, 0, 12.5)
    return parse_plan([*pebbles, *giraffe(True), extra], source="test")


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


# --- Replanner --------------------------------------------------------------------------------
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


def test_snap_leaves_a_block_far_from_any_support_alone():
    blocks = giraffe(True)
    blocks[6]["position"]["z"] = 180.0  # 47.5 mm above the neck: not a slip, keep it
    plan, report = snap_heights(parse_plan(blocks, source="t"))
    assert plan.blocks[6].position.z == 180.0
    assert report.changed == [] and report.kept[0].gap_mm == 47.5


def test_history_lists_every_plan_with_its_outcome_and_feedback(blockset):
    feedback = Feedback(resemblance="a bench", suggestions=["add a neck"])
    history = [
        record(0, plan_with_missing(), missing=["25x25x25-cuboid_7"], feedback=feedback),
        record(1, parse_plan(giraffe(True), source="t"), stable=False),
    ]
    text = format_history(history, blockset)
    entries = json.loads(text)
    assert [e["iteration"] for e in entries] == [0, 1]
    assert entries[0]["outcome"]["missing_blocks"] == ["25x25x25-cuboid_7 (step 13)"]
    assert entries[0]["feedback"]["suggestions"] == ["add a neck"]
    assert entries[1]["outcome"]["stable_under_gravity"] is False
    assert entries[1]["plan"][4] == {
        "step": 5,
        "name": "torso_slab",
        "shape": "cuboid",
        "dimensions": {"x": 90, "y": 70, "z": 20},
        "position": {"x": 0, "y": 0, "z": 60},
        "yaw": 0,
        "color": [0.8, 0.6, 0.2, 1],
    }


# --- Selector ---------------------------------------------------------------------------------
def test_selector_drops_missing_blocks_and_prefers_stable_without_a_call(fake_openai, client, ctx):
    plan = parse_plan(giraffe(True), source="t")
    history = [
        record(0, plan, missing=["25x25x25-cuboid_7"]),
        record(1, plan, stable=False),
        record(2, plan, stable=True),
        record(3, plan, stable=False),
    ]
    selection = llm_agents(client).selector.select(ctx, history)
    assert selection.iteration == 2
    assert fake_openai.requests == []
    assert "missing blocks" in selection.reason and "unstable" in selection.reason


def test_selector_asks_both_orders_and_a_disagreement_goes_to_the_later(
    fake_openai, client, ctx, tmp_path
):
    plan = parse_plan(giraffe(True), source="t")
    renders = [png(tmp_path / f"render_{i}.png", 40 * i) for i in range(2)]
    history = [record(i, plan, render=renders[i]) for i in range(2)]
    fake_openai.push('{"winner": "A"}', '{"reason": "first one", "winner": "A"}')
    selection = llm_agents(client).selector.select(ctx, history)

    assert selection.iteration == 1
    first, second = fake_openai.requests
    assert first["temperature"] == 0.0 and second["temperature"] == 0.0
    assert image_urls(first) == list(reversed(image_urls(second)))
    (match,) = selection.bracket
    assert match["iterations"] == [0, 1] and match["winner"] == 1
    assert [a["answer"] for a in match["answers"]] == ["A", "A"]
    assert "disagreed" in match["reason"]


def test_selector_knockout_follows_agreeing_answers(fake_openai, client, ctx, tmp_path):
    plan = parse_plan(giraffe(True), source="t")
    history = [record(i, plan, render=png(tmp_path / f"r{i}.png", 30 * i)) for i in range(3)]
    # round 1: 0 vs 1 (both orders pick 0); 2 has a bye; round 2: 0 vs 2 (both pick 2)
    fake_openai.push('{"winner": "A"}', '{"winner": "B"}', '{"winner": "B"}', '{"winner": "A"}')
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 2
    assert [m["winner"] for m in selection.bracket] == [0, 2]
    assert [m["round"] for m in selection.bracket] == [1, 2]


def test_selector_renders_a_missing_render_into_the_work_dir(fake_openai, client, ctx):
    plan = parse_plan(giraffe(True), source="t")
    history = [record(0, plan), record(1, plan)]
    fake_openai.push('{"winner": "B"}', '{"winner": "A"}')
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 1
    assert (ctx.work_dir / "selector" / "render_00.png").is_file()
    assert len(image_urls(fake_openai.requests[0])) == 2


def test_selector_without_complete_plans_picks_the_fewest_missing(fake_openai, client, ctx):
    plan = parse_plan(giraffe(True), source="t")
    history = [
        record(0, plan, missing=["a_1"]),
        record(1, plan, missing=["a_1", "b_1"]),
        record(2, plan, missing=["c_1"], stable=False),
    ]
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 0
    assert "fewest" in selection.reason
    assert fake_openai.requests == []


# --- wiring -----------------------------------------------------------------------------------
def test_llm_agents_report_the_clients_usage_and_every_stage_is_named(fake_openai, client, ctx):
    agents = llm_agents(client)
    assert agents.kind == "llm" and callable(agents.usage)
    fake_openai.push("plan", "order", json.dumps(giraffe(True)))
    agents.replanner.replan(ctx, [record(0, parse_plan(giraffe(True), source="t"))])
    assert agents.usage().calls == 3
    assert {"replan.replan", "replan.order", "replan.position"} <= set(STAGES)


def test_every_template_renders():
    systems = {
        name: render_prompt(name)
        for name in ("design_system", "judge_system", "replan_system", "select_system")
    }
    assert all(len(text) > 100 for text in systems.values())
    assert len(set(systems.values())) == len(systems)  # each role has its own instructions
    assert "giraffe" in render_prompt("select_user", target="giraffe")
    with pytest.raises(jinja2.UndefinedError):  # a forgotten value fails, never renders blank
        render_prompt("select_user")
