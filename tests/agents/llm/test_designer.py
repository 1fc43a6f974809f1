"""The LLM Designer: four stages in one conversation, parser errors sent back, replay.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

import itertools
import json

from idfra.agents.llm import llm_agents
from idfra.llm import LLMClient
from tests.agents.llm.builders import (
    giraffe,
    texts,
)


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
