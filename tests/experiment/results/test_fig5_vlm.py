"""Fig. 5's VLM judge against the local scripted Chat Completions server: the Selector's
pairwise question in both orders, a split or a failed answer is equal, no render no call."""

from __future__ import annotations

import base64
import io
import json
from collections.abc import Callable
from pathlib import Path
from typing import Any

from PIL import Image

from idfra.experiment.results.fig5 import IterationFacts, VlmJudge, cumulative_scores
from idfra.llm import LLMClient
from tests.evaluation.helpers import write_png
from tests.fake_openai_server import FakeOpenAIServer, is_reask

# each iteration's render is one flat colour; its red channel says how good the judge finds it
REDS = {0: 50, 1: 200, 2: 100}


def red_of_images(request: dict[str, Any]) -> list[int]:
    """The red channel of each image the request shows, in order (A, then B)."""
    reds = []
    for message in request["messages"]:
        if not isinstance(message.get("content"), list):
            continue
        for part in message["content"]:
            if part.get("type") == "image_url":
                data = part["image_url"]["url"].split(",", 1)[1]
                image = Image.open(io.BytesIO(base64.b64decode(data))).convert("RGB")
                reds.append(image.getpixel((0, 0))[0])
    return reds


def prefers_redder(request: dict[str, Any]) -> str:
    a, b = red_of_images(request)
    return json.dumps({"reason": "redder", "winner": "A" if a > b else "B"})


def facts(tmp_path: Path, *, render: bool = True) -> list[IterationFacts]:
    return [
        IterationFacts(
            i, 0, True, write_png(tmp_path / f"{i}.png", (red, 0, 0)) if render else None
        )
        for i, red in REDS.items()
    ]


def scores(tmp_path: Path, reply: Callable[[dict[str, Any]], str], **kw: bool):
    with FakeOpenAIServer(default=reply) as server:
        client = LLMClient(base_url=server.url, model="judge-model", api_key="sk-test", env={})
        try:
            got = cumulative_scores(
                "giraffe", 0, facts(tmp_path, **kw), VlmJudge(client, {"giraffe": "giraffe"})
            )
        finally:
            client.close()
        return got, server.requests


def test_a_judge_that_agrees_in_both_orders_decides(tmp_path: Path):
    got, requests = scores(tmp_path, prefers_redder)
    # 1 vs 0: 1 is redder -> 1; 2 vs 0: 2 is redder -> 1; 2 vs 1: 1 is redder -> 0
    assert got == [1, 1]
    assert len(requests) == 6 and not any(is_reask(r) for r in requests)
    # each pair is asked later-first, then earlier-first, deterministically
    assert [red_of_images(r) for r in requests] == [
        [200, 50], [50, 200], [100, 50], [50, 100], [100, 200], [200, 100],
    ]  # fmt: skip
    assert {r["temperature"] for r in requests} == {0.0}
    assert {r["model"] for r in requests} == {"judge-model"}
    texts = json.dumps(requests[0]["messages"])
    assert "giraffe" in texts and "Image A:" in texts and "Image B:" in texts


def test_a_judge_that_always_picks_the_first_image_is_a_split_and_equal(tmp_path: Path):
    got, requests = scores(tmp_path, lambda r: '{"winner": "A"}')
    assert got == [1, 2] and len(requests) == 6


def test_a_judge_that_always_picks_the_second_image_is_a_split_too(tmp_path: Path):
    got, _ = scores(tmp_path, lambda r: '{"winner": "B"}')
    assert got == [1, 2]


def test_an_answer_that_stays_invalid_makes_the_pair_equal(tmp_path: Path):
    def later_order_invalid(request: dict[str, Any]) -> str:
        a, b = red_of_images(request)
        if (a, b) == (200, 50):  # 1 vs 0, asked later-first: never a valid answer
            return "no verdict here"
        return prefers_redder(request)

    got, requests = scores(tmp_path, later_order_invalid)
    # 1 vs 0 is now equal (1); the others as before
    assert got == [1, 1]
    assert sum(1 for r in requests if not is_reask(r)) == 6
    assert any(is_reask(r) for r in requests)


def test_an_invalid_answer_turns_a_loss_into_equal(tmp_path: Path):
    def earlier_wins_unless_invalid(request: dict[str, Any]) -> str:
        if red_of_images(request) == [200, 100]:  # 2 vs 1 asked earlier-first
            return "[]"
        return prefers_redder(request)

    got, _ = scores(tmp_path, earlier_wins_unless_invalid)
    assert got == [1, 2]  # 2 vs 1 was a loss (0), now equal (1)


def test_without_renders_the_judge_asks_nothing_and_calls_them_equal(tmp_path: Path):
    got, requests = scores(tmp_path, prefers_redder, render=False)
    assert got == [1, 2] and requests == []


def test_each_question_is_recorded_as_a_fig5_sample_of_its_run_and_order(tmp_path: Path):
    with FakeOpenAIServer(default=prefers_redder) as server:
        client = LLMClient(
            base_url=server.url, model="judge-model", api_key="sk-test", env={},
            run_dir=tmp_path / "evaluation",
        )  # fmt: skip
        try:
            judge = VlmJudge(client, {"giraffe": "giraffe"})
            assert cumulative_scores("giraffe", 3, facts(tmp_path)[:2], judge) == [1]
        finally:
            client.close()
    calls = (tmp_path / "evaluation" / "llm" / "calls.jsonl").read_text().splitlines()
    entries = [json.loads(line) for line in calls]
    assert [(e["stage"], e["sample_key"]) for e in entries] == [
        ("evaluate.fig5", "fig5-3-1-0"),
        ("evaluate.fig5", "fig5-3-0-1"),
    ]


def test_a_pair_with_one_render_missing_is_equal_without_a_question(tmp_path: Path):
    later, earlier = facts(tmp_path)[1], IterationFacts(0, 0, True, None)
    with FakeOpenAIServer(default=prefers_redder) as server:
        client = LLMClient(base_url=server.url, model="judge-model", api_key="sk-test", env={})
        try:
            judge = VlmJudge(client, {"giraffe": "giraffe"})
            assert judge.verdict("giraffe", 0, later, earlier) == "equal"
            assert judge.verdict("giraffe", 0, earlier, later) == "equal"
        finally:
            client.close()
        assert server.requests == []
