"""llm_agents wiring and the prompt templates.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

import json

import jinja2
import pytest

from idfra.agents.llm import STAGES, llm_agents
from idfra.agents.llm.prompts import render_prompt
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    giraffe,
    record,
)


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
