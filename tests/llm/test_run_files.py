"""What a client leaves in the run directory: transcript lines, image files, cache entries."""

from __future__ import annotations

import base64
import io
from collections.abc import Callable
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

from idfra.errors import LLMError
from idfra.llm import LLMClient, read_transcript, system_message, user_message
from tests.fake_openai_server import FakeOpenAIServer, Status, image_details, image_urls
from tests.llm.conftest import API_KEY, VALID, Verdict

MakeClient = Callable[..., LLMClient]


def _png(color: tuple[int, int, int]) -> bytes:
    buffer = io.BytesIO()
    Image.new("RGB", (8, 8), color).save(buffer, format="PNG")
    return buffer.getvalue()


def _judge_prompt(tmp_path: Path, detail: str = "low") -> list[dict]:
    jpeg_path = tmp_path / "final_view.jpg"
    Image.new("RGB", (8, 8), (89, 169, 79)).save(jpeg_path, format="JPEG")
    keyframes = [_png((255, 0, 0)), Image.new("RGBA", (8, 8), (0, 0, 255, 255)), jpeg_path]
    return [
        system_message("You judge block builds."),
        user_message("Judge these keyframes.", keyframes, detail=detail),  # type: ignore[arg-type]
    ]


def test_images_are_sent_as_data_urls_with_the_chosen_detail(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, tmp_path: Path
):
    fake_openai.push(VALID)
    _, record = make_client().ask_json(
        _judge_prompt(tmp_path, "high"), Verdict, stage="judge", temperature=0.4
    )

    sent = fake_openai.requests[0]
    urls = image_urls(sent)
    assert [url.split(";")[0] for url in urls] == [
        "data:image/png",
        "data:image/png",
        "data:image/jpeg",
    ]
    assert base64.b64decode(urls[0].split(",", 1)[1]) == _png((255, 0, 0))
    assert image_details(sent) == ["high"] * 3
    assert record.usage.images_sent == 3


def test_each_call_is_one_transcript_line_with_images_as_files(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, run_dir: Path, tmp_path: Path
):
    fake_openai.push("not json", VALID)
    make_client().ask_json(
        _judge_prompt(tmp_path), Verdict, stage="judge", temperature=0.4, sample_key=3
    )

    lines = read_transcript(run_dir)
    assert [(e["attempt"], e["ok"]) for e in lines] == [(1, False), (2, True)]
    first = lines[0]
    assert (first["stage"], first["model"], first["temperature"]) == ("judge", "gpt-4o", 0.4)
    assert first["sample_key"] == "3"
    assert first["response"] == "not json"
    assert "no JSON" in first["error"]
    assert first["usage"]["input_tokens"] > 0
    assert first["latency_s"] > 0
    references = [p["image_url"] for p in first["messages"][1]["content"][1:]]
    assert [r["file"].rsplit(".", 1)[1] for r in references] == ["png", "png", "jpg"]
    for reference in references:
        assert reference["detail"] == "low"
        assert (run_dir / reference["file"]).is_file()
        assert "url" not in reference
    # the re-ask resends the same images; each is stored once
    assert len(list((run_dir / "llm" / "images").iterdir())) == 3
    assert "base64" not in (run_dir / "llm" / "calls.jsonl").read_text()


def test_the_api_key_reaches_no_file_of_the_run(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, run_dir: Path, tmp_path: Path
):
    fake_openai.push(VALID, Status(401, f"Incorrect API key provided: {API_KEY}"))
    client = make_client()
    client.ask_json(_judge_prompt(tmp_path), Verdict, stage="judge", temperature=0.4)
    with pytest.raises(LLMError):
        client.ask_json(_judge_prompt(tmp_path), Verdict, stage="judge", temperature=0.0)

    files = [path for path in run_dir.rglob("*") if path.is_file()]
    assert len(files) > 4  # transcript, cache entry, images
    for path in files:
        assert API_KEY.encode() not in path.read_bytes(), path
    assert read_transcript(run_dir)[-1]["error"].startswith("judge: HTTP 401")


def test_a_resumed_run_replays_from_the_cache_without_a_network_call(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, run_dir: Path, tmp_path: Path
):
    fake_openai.push("```json\n{broken", VALID)
    prompt = _judge_prompt(tmp_path)
    first, _ = make_client().ask_json(prompt, Verdict, stage="judge", temperature=0.4)
    assert len(fake_openai.requests) == 2

    resumed = make_client()  # same run directory, a fresh process's client
    replayed, record = resumed.ask_json(prompt, Verdict, stage="judge", temperature=0.4)

    assert replayed == first
    assert len(fake_openai.requests) == 2  # the server saw nothing new
    assert (record.cached, record.attempts, record.usage.cost_usd) == (True, 2, 0.0)
    assert (resumed.usage.calls, resumed.usage.cache_hits) == (0, 2)
    assert [e["cached"] for e in read_transcript(run_dir)] == [False, False, True, True]


def test_a_new_run_samples_afresh(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, tmp_path: Path
):
    fake_openai.push(VALID, VALID)
    make_client(run_dir=tmp_path / "run-a").ask_json(
        _judge_prompt(tmp_path), Verdict, stage="judge", temperature=0.4
    )
    make_client(run_dir=tmp_path / "run-b").ask_json(
        _judge_prompt(tmp_path), Verdict, stage="judge", temperature=0.4
    )
    assert len(fake_openai.requests) == 2


@pytest.mark.parametrize(
    "change",
    [
        {"sample_key": 1},
        {"temperature": 0.5},
        {"stage": "position"},
    ],
)
def test_the_cache_key_tells_requests_apart(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, change: dict
):
    fake_openai.push(VALID, VALID)
    client = make_client()
    prompt = [user_message("Judge it.", [np.zeros((4, 4, 3), dtype=np.uint8)])]
    ask = {"stage": "judge", "temperature": 0.4, "sample_key": 0}
    client.ask_json(prompt, Verdict, **ask)
    client.ask_json(prompt, Verdict, **(ask | change))
    assert len(fake_openai.requests) == 2


def test_a_different_image_misses_the_cache(fake_openai: FakeOpenAIServer, make_client: MakeClient):
    fake_openai.push(VALID, VALID)
    client = make_client()
    for color in ((1, 2, 3), (4, 5, 6)):
        prompt = [user_message("Judge it.", [_png(color)])]
        client.ask_json(prompt, Verdict, stage="judge", temperature=0.4)
    assert len(fake_openai.requests) == 2


def test_a_resumed_run_replays_answers_given_after_a_format_fallback(
    fake_openai: FakeOpenAIServer, make_client: MakeClient
):
    def reply(request: dict) -> Status | str:
        if "response_format" in request:
            return Status(400, "response_format unsupported")
        return VALID

    fake_openai.default = reply
    make_client().ask_json([user_message("Judge it.")], Verdict, stage="judge", temperature=0.4)
    seen = len(fake_openai.requests)

    resumed = make_client()
    resumed.ask_json([user_message("Judge it.")], Verdict, stage="judge", temperature=0.4)
    assert len(fake_openai.requests) == seen
    assert resumed.response_format == "none"


def test_without_a_run_directory_nothing_is_written_or_cached(
    fake_openai: FakeOpenAIServer, make_client: MakeClient, run_dir: Path
):
    fake_openai.push(VALID, VALID)
    client = make_client(run_dir=None)
    for _ in range(2):
        client.ask_json([user_message("Judge it.")], Verdict, stage="judge", temperature=0.4)
    assert len(fake_openai.requests) == 2
    assert not run_dir.exists()
