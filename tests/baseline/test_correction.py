"""Blox-Net's correction: what the model is shown, and how its answer is lowered."""

from __future__ import annotations

import json

from idfra.agents.base import Context
from idfra.baseline import LLMCorrector
from idfra.baseline.correction import (
    CORRECTION_VIEWS,
    HIGHLIGHT_RGBA,
    OTHER_RGBA,
    dropped,
    highlighted,
    positions_json,
)
from idfra.baseline.stability import Instability
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.config import BLOXNET_CORRECTION_TEMPERATURE
from idfra.llm import LLMClient
from tests.fake_openai_server import image_urls, message_texts
from tests.plans import cuboid, plan

CUBE = (25, 25, 25)


def _two_cubes():
    return plan(cuboid(0, 0, 12.5, CUBE, name="base"), cuboid(0, 0, 90, CUBE, name="tête"))


def test_dropping_lowers_every_block_onto_its_supports():
    lowered = dropped(_two_cubes())
    assert [b.position.z for b in lowered.blocks] == [12.5, 37.5]
    assert [b.name for b in lowered.blocks] == ["base", "tête"]


def test_the_positions_shown_have_no_z_and_keep_names_as_written():
    text = positions_json(_two_cubes())
    blocks = json.loads(text)
    assert [set(b["position"]) for b in blocks] == [{"x", "y"}, {"x", "y"}]
    assert [b["name"] for b in blocks] == ["base", "tête"]
    assert "tête" in text and text.startswith('[\n {\n  "name"')  # one-space indent, UTF-8


def test_the_fallen_block_is_red_and_every_other_white():
    marked = highlighted(_two_cubes(), 1)
    assert [b.color for b in marked.blocks] == [OTHER_RGBA, HIGHLIGHT_RGBA]
    assert [b.position for b in marked.blocks] == [b.position for b in _two_cubes().blocks]


def test_the_correction_request_shows_the_plan_the_fall_and_two_marked_views(fake_openai, tmp_path):
    giraffe = load_blockset("giraffe")
    falling = _two_cubes()
    report = check_plan(falling, giraffe, physics=False).report
    fell = Instability(1, "tête", 1, "tête", (3.0, -4.0, -77.5), 78.0, 0.5)
    fake_openai.push(json.dumps([cuboid(0, 0, None, CUBE, name="fixed")]))
    with LLMClient(base_url=fake_openai.url, api_key="sk-test", max_retries=0) as client:
        corrected = LLMCorrector(client).correct(
            Context("a tower", giraffe), falling, report, fell, sample_key="0:1"
        )
    assert [b.name for b in corrected.blocks] == ["fixed"]
    assert corrected.blocks[0].position.z == 12.5  # lowered onto the table
    [request] = fake_openai.requests
    system, user = message_texts(request, role="system"), "\n".join(message_texts(request, "user"))
    assert system and "robot" in system[0]
    assert "a tower" in user and '"name": "tête"' in user and "-77.50" in user
    assert '"number_available"' in user  # the blocks it may use
    assert len(image_urls(request)) == len(CORRECTION_VIEWS) == 2
    assert request["temperature"] == BLOXNET_CORRECTION_TEMPERATURE


def test_without_images_the_request_is_text_only(fake_openai):
    giraffe = load_blockset("giraffe")
    falling = _two_cubes()
    report = check_plan(falling, giraffe, physics=False).report
    fell = Instability(1, "tête", 1, "tête", (0.0, 0.0, -77.5), 77.5, 0.0)
    fake_openai.push(json.dumps([cuboid(0, 0, None, CUBE)]))
    with LLMClient(base_url=fake_openai.url, api_key="sk-test", max_retries=0) as client:
        LLMCorrector(client, images=False).correct(
            Context("a tower", giraffe), falling, report, fell, sample_key="0:1"
        )
    assert image_urls(fake_openai.requests[0]) == []
