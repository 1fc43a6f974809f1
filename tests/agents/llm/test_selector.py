"""The LLM Selector: disqualification, stable first, knockout in both orders.

Against a real Chat Completions server on 127.0.0.1, with scripted answers.
"""

from __future__ import annotations

from idfra.agents.llm import LLMSelector, SideBySide, llm_agents
from idfra.llm import LLMClient
from idfra.plan import parse_plan
from tests.agents.llm.builders import (
    giraffe,
    png,
    record,
)
from tests.fake_openai_server import FakeOpenAIServer, Text, image_urls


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
    assert selection.reason == (
        "iterations 0 disqualified for missing blocks; iterations 1, 3 unstable, out without a "
        "model call; iteration 2 is the only candidate left"
    )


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


def _with_margin(rec, margin_mm: float):
    rec.check = rec.check.model_copy(update={"placement_margin_mm": margin_mm})
    return rec


def test_selector_drops_stable_plans_whose_margin_is_below_the_placement_error(
    fake_openai, client, ctx
):
    plan = parse_plan(giraffe(True), source="t")
    history = [
        _with_margin(record(0, plan), 1.5),
        _with_margin(record(1, plan), 6.0),
        _with_margin(record(2, plan), 0.5),
    ]
    selection = llm_agents(client).selector.select(ctx, history)  # error: 2 mm by default
    assert selection.iteration == 1
    assert fake_openai.requests == []
    assert "iterations 0, 2 have smaller placement margins" in selection.reason


def test_selector_asks_the_model_when_every_margin_covers_the_error(
    fake_openai, client, ctx, tmp_path
):
    plan = parse_plan(giraffe(True), source="t")
    history = [
        _with_margin(record(i, plan, render=png(tmp_path / f"m{i}.png", 50 * i)), m)
        for i, m in enumerate([2.5, 9.0])
    ]
    fake_openai.push('{"winner": "B"}', '{"winner": "A"}')  # both orders pick iteration 1
    selection = llm_agents(client).selector.select(ctx, history)
    assert selection.iteration == 1 and len(fake_openai.requests) == 2


def _prefers_two_then_the_lower(request) -> Text:
    """Shown iterations i (A) and j (B) by their renders' red shade (30 i): 2 beats anyone,
    else the lower iteration wins; in both orders alike. Each answer takes 0.15 s."""
    import base64
    import io

    from PIL import Image

    shown = [
        Image.open(io.BytesIO(base64.b64decode(url.split(",", 1)[1]))).getpixel((0, 0))[0] // 30
        for url in image_urls(request)
    ]
    a, b = shown
    pick = a if a == 2 or (b != 2 and a < b) else b
    return Text('{"winner": "%s"}' % ("A" if pick == a else "B"), delay_s=0.15)


def test_a_rounds_asks_go_to_the_server_at_once_and_give_the_bracket_of_one_at_a_time(
    fake_openai, client, ctx, tmp_path
):
    plan = parse_plan(giraffe(True), source="t")
    history = [record(i, plan, render=png(tmp_path / f"r{i}.png", 30 * i)) for i in range(4)]
    fake_openai.default = _prefers_two_then_the_lower
    at_once = LLMSelector(client, side_by_side=SideBySide(8)).select(ctx, history)
    assert fake_openai.max_in_flight == 4  # round 1: two matches, each in both orders
    assert len(fake_openai.requests) == 6
    assert at_once.iteration == 2
    assert [(m["iterations"], m["winner"], m["round"]) for m in at_once.bracket] == [
        ([0, 1], 0, 1),
        ([2, 3], 2, 1),
        ([0, 2], 2, 2),
    ]
    assert [[a["A"] for a in m["answers"]] for m in at_once.bracket] == [[0, 1], [2, 3], [0, 2]]
    with FakeOpenAIServer(default=_prefers_two_then_the_lower) as serial_server:
        with LLMClient(
            base_url=serial_server.url, api_key="sk-test", run_dir=tmp_path / "serial", env={}
        ) as serial_client:
            serial = LLMSelector(serial_client).select(ctx, history)
        assert serial_server.max_in_flight == 1
    assert serial.bracket == at_once.bracket
