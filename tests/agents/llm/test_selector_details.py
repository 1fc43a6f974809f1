"""The Selector's details: its reasons word for word, the margin rule's edges, what a match
asks (prompts, images, stage, sample keys) and how a failed ask is recorded.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.agents.base import Context, IterationRecord
from idfra.agents.llm import LLMSelector
from idfra.agents.llm.prompts import render_prompt
from idfra.llm import LLMClient
from idfra.plan import parse_plan
from tests.agents.llm.builders import giraffe, png, record
from tests.fake_openai_server import FakeOpenAIServer, Status, Text


def _records(tmp_path: Path, n: int, **each: object) -> list[IterationRecord]:
    plan = parse_plan(giraffe(True), source="t")
    return [
        record(i, plan, render=png(tmp_path / f"r{i}.png", 30 * i), **each)  # type: ignore[arg-type]
        for i in range(n)
    ]


def _with_margin(rec: IterationRecord, margin_mm: float | None) -> IterationRecord:
    rec.check = rec.check.model_copy(update={"placement_margin_mm": margin_mm})
    return rec


def test_nothing_to_select_from_is_refused_by_name(client, ctx):
    with pytest.raises(ValueError, match=r"^nothing to select from: the run has no iterations$"):
        LLMSelector(client).select(ctx, [])


def test_every_plan_missing_blocks_the_fewest_then_the_stable_then_the_later(
    fake_openai, client, ctx
):
    plan = parse_plan(giraffe(True), source="t")
    history = [
        record(0, plan, missing=["a_1"]),
        record(1, plan, missing=["a_1"]),
        record(2, plan, missing=["a_1"], stable=False),
        record(3, plan, missing=["a_1", "b_1"]),
    ]
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 1
    assert selection.reason == (
        "every plan asks for missing blocks; chose the one with the fewest (1), then stable, "
        "then the later one"
    )
    assert fake_openai.requests == []


def test_margins_below_the_robots_error_decide_before_the_model_and_none_counts_as_zero(
    fake_openai, client, ctx, tmp_path
):
    history = _records(tmp_path, 4)
    for rec, margin in zip(history, (None, 0.5, 0.8, 0.8), strict=True):
        _with_margin(rec, margin)
    fake_openai.push('{"winner": "A"}', '{"winner": "B"}')  # 2 vs 3: both orders pick 2
    placement = Context(
        target="giraffe", blockset=ctx.blockset, work_dir=ctx.work_dir, placement_error_mm=2.0
    )
    selection = LLMSelector(client).select(placement, history)
    assert selection.iteration == 2
    assert selection.reason == (
        "iterations 0, 1 have smaller placement margins than 0.8 mm (robot placement error 2 "
        "mm), out without a model call; iteration 2 won a knockout of 2 stable candidates "
        "(1 matches)"
    )
    assert len(fake_openai.requests) == 2


def test_margins_that_all_cover_the_error_leave_every_stable_plan_in(
    fake_openai, client, ctx, tmp_path
):
    history = [
        _with_margin(rec, m) for rec, m in zip(_records(tmp_path, 2), (2.5, 9.0), strict=True)
    ]
    fake_openai.push('{"winner": "B"}', '{"winner": "A"}')  # both orders pick 1
    selection = LLMSelector(client).select(ctx, history)  # the error is 2 mm by default
    assert selection.iteration == 1
    assert selection.reason == "iteration 1 won a knockout of 2 stable candidates (1 matches)"
    (match,) = selection.bracket
    assert match["reason"] == "both orders chose iteration 1"
    assert match["answers"] == [
        {"A": 0, "B": 1, "answer": "B", "winner": 1, "reason": ""},
        {"A": 1, "B": 0, "answer": "A", "winner": 1, "reason": ""},
    ]


def test_a_match_asks_with_the_select_prompts_both_images_at_the_detail_and_its_keys(
    fake_openai, client, ctx, tmp_path
):
    history = _records(tmp_path, 2)
    fake_openai.push('{"winner": "A", "reason": "taller"}', '{"winner": "B"}')
    LLMSelector(client, image_detail="low").select(ctx, history)
    first = fake_openai.requests[0]
    system, user = first["messages"]
    assert system == {"role": "system", "content": render_prompt("select_system")}
    assert user["role"] == "user"
    kinds = [
        (p["type"], p.get("text"), p.get("image_url", {}).get("detail")) for p in user["content"]
    ]
    assert kinds == [
        ("text", render_prompt("select_user", target="giraffe"), None),
        ("text", "Image A:", None),
        ("image_url", None, "low"),
        ("text", "Image B:", None),
        ("image_url", None, "low"),
    ]
    lines = (tmp_path / "run" / "llm" / "calls.jsonl").read_text().splitlines()
    calls = [json.loads(line) for line in lines]
    assert [(c["stage"], c["sample_key"]) for c in calls] == [
        ("select", "select-0-1"),
        ("select", "select-1-0"),
    ]


def test_a_failed_ask_is_recorded_with_its_error_and_makes_the_match_a_tie(ctx, tmp_path):
    history = _records(tmp_path, 2)
    with FakeOpenAIServer() as server:
        url = server.url
        server.push(Status(500, "the server fell over"), Text('{"winner": "A"}'))
        with LLMClient(
            base_url=server.url, api_key="sk-test", env={}, max_retries=0, answer_attempts=1
        ) as client:
            selection = LLMSelector(client).select(ctx, history)
    (match,) = selection.bracket
    failed, answered = match["answers"]
    assert set(failed) == {"A", "B", "answer", "winner", "error"}
    assert (failed["A"], failed["B"], failed["answer"], failed["winner"]) == (0, 1, None, None)
    assert failed["error"].startswith(f"select: HTTP 500 from {url}")
    assert failed["error"].endswith("gave up after 1 try")
    assert answered == {"A": 1, "B": 0, "answer": "A", "winner": 1, "reason": ""}
    assert (selection.iteration, match["winner"]) == (1, 1)
    assert match["reason"] == "the two orders disagreed: a tie, the later iteration 1 wins"


def test_without_a_work_dir_the_missing_renders_are_drawn_in_a_scratch_folder(
    fake_openai, client, ctx, tmp_path, monkeypatch
):
    plan = parse_plan(giraffe(True), source="t")
    history = [record(0, plan), record(1, plan)]
    fake_openai.push('{"winner": "B"}', '{"winner": "A"}')
    monkeypatch.chdir(tmp_path)
    nowhere = Context(target="giraffe", blockset=ctx.blockset, work_dir=None)
    assert LLMSelector(client).select(nowhere, history).iteration == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == ["run"]  # the client's, no render


def test_two_stable_plans_below_the_error_are_told_apart_by_margin_alone(
    fake_openai, client, ctx, tmp_path
):
    history = [
        _with_margin(rec, m) for rec, m in zip(_records(tmp_path, 2), (1.5, 0.5), strict=True)
    ]
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 0 and fake_openai.requests == []
    assert selection.reason.endswith("iteration 0 is the only candidate left")


def test_a_knockout_among_unstable_plans_does_not_call_them_stable(
    fake_openai, client, ctx, tmp_path
):
    history = _records(tmp_path, 2, stable=False)
    fake_openai.push('{"winner": "A"}', '{"winner": "B"}')  # both orders pick 0
    selection = LLMSelector(client).select(ctx, history)
    assert selection.iteration == 0
    assert selection.reason == "iteration 0 won a knockout of 2 candidates (1 matches)"
