"""The loop with the LLM agents against a real Chat Completions server on 127.0.0.1.

The server answers by temperature only (the paper fixes one per stage), as an unseen
scripted server would: 0.5 design/replan/order, 0.25 position, 0.4 judge, 0 selector.
"""

from __future__ import annotations

import json
import signal
import subprocess
import time
from pathlib import Path

import pytest

from tests.cli_runner import finish, idfra_popen
from tests.fake_openai_server import Status, Text, by_temperature, image_urls, message_texts

SECRET = "sk-test-secret-do-not-store-0123456789"

LEGS = [(-32.5, 22.5), (32.5, 22.5), (-32.5, -22.5), (32.5, -22.5)]


def giraffe_blocks(with_z: bool, extra_cube: bool = False) -> list[dict]:
    blocks = []
    for i, (x, y) in enumerate(LEGS):
        blocks.append(
            {
                "name": f"leg {i}",
                "shape": "cuboid",
                "dimensions": {"x": 25, "y": 25, "z": 50},
                "color": [0.8, 0.6, 0.2, 1],
                "position": {"x": x, "y": y, **({"z": 25} if with_z else {})},
                "yaw": 0,
            }
        )
    blocks.append(
        {
            "name": "spotted body",
            "shape": "cuboid",
            "dimensions": {"x": 90, "y": 70, "z": 20},
            "color": [0.9, 0.7, 0.3, 1],
            "position": {"x": 0, "y": 0, **({"z": 60} if with_z else {})},
            "yaw": 0,
        }
    )
    blocks.append(
        {
            "name": "long neck",
            "shape": "cuboid",
            "dimensions": {"x": 25, "y": 25, "z": 50},
            "color": [0.9, 0.7, 0.3, 1],
            "position": {"x": 32.5, "y": 0, **({"z": 95} if with_z else {})},
            "yaw": 0,
        }
    )
    if extra_cube:  # a size the giraffe set does not have
        blocks.append(
            {
                "name": "horn stub",
                "shape": "cuboid",
                "dimensions": {"x": 33, "y": 33, "z": 10},
                "color": [0.3, 0.2, 0.1, 1],
                "position": {"x": -30, "y": 0, **({"z": 75} if with_z else {})},
                "yaw": 0,
            }
        )
    return blocks


FEEDBACK = json.dumps(
    {
        "unavailable_blocks": "none",
        "missing_block_impact": "none",
        "resemblance": "a four-legged animal with a neck",
        "suggestions": ["add a head on the neck"],
    }
)


def script(plans_with_z: list[str], design_plan: str) -> object:
    return by_temperature(
        {
            0.5: design_plan,
            0.25: plans_with_z,
            0.4: FEEDBACK,
            0.0: '{"winner": "B"}',
        }
    )


def run_cli(*args: str, url: str, **kwargs) -> subprocess.Popen[str]:
    return idfra_popen(
        "run", *args, "--base-url", url, "--no-gif", env={"OPENAI_API_KEY": SECRET}, **kwargs
    )


def run_giraffe(url: str, out: Path, iterations: int) -> dict:
    """`idfra run giraffe` to the end; its run.json as printed with --json."""
    code, stdout, stderr = finish(
        run_cli(
            "giraffe",
            "--blocks",
            "giraffe",
            "--iterations",
            str(iterations),
            "--out",
            str(out),
            "--json",
            url=url,
        )
    )
    assert code == 0, stderr
    return json.loads(stdout)


def all_files_text(root: Path) -> str:
    chunks = []
    for path in root.rglob("*"):
        if path.is_file():
            chunks.append(path.read_bytes().decode("utf-8", errors="ignore"))
    return "\n".join(chunks)


@pytest.mark.timeout(900)
def test_three_iteration_llm_run(fake_openai, tmp_path: Path):
    good = json.dumps({"blocks": giraffe_blocks(with_z=True)})
    with_missing = json.dumps(giraffe_blocks(with_z=True, extra_cube=True))
    truncated = with_missing[: len(with_missing) // 2]  # an answer cut off mid-plan
    fake_openai.default = script(
        [truncated, with_missing, "```json\n" + good + "\n```"],
        json.dumps(giraffe_blocks(with_z=False)),
    )
    fake_openai.push(Status(429, headers={"Retry-After": "0.01"}))  # the very first call
    out = tmp_path / "run"
    summary = run_giraffe(fake_openai.url, out, iterations=3)
    assert summary["agent"] == "llm" and summary["model"] == "gpt-4o"
    assert [it["index"] for it in summary["iterations"]] == [0, 1, 2]
    # iteration 1 used a block that does not exist: named missing, and never selected
    assert summary["iterations"][1]["missing_blocks"] == ["33x33x10-cuboid_1"]
    assert summary["selected_iteration"] in (0, 2)
    assert summary["usage"]["calls"] >= 3 * 4
    assert summary["usage"]["cost_usd"] > 0

    # the cut-off plan was asked again, with the error, at the Position temperature
    positions = [r for r in fake_openai.requests if r.get("temperature") == 0.25]
    assert len(positions) == 3
    assert positions[1]["messages"][-2]["content"] == truncated
    temperatures = {r.get("temperature") for r in fake_openai.requests}
    assert {0.5, 0.25, 0.4} <= temperatures
    judge_requests = [r for r in fake_openai.requests if r.get("temperature") == 0.4]
    assert len(judge_requests) == 3
    for request in judge_requests:
        assert len(image_urls(request)) >= 2
        text = "\n".join(message_texts(request))
        for name in ("spotted body", "long neck", "horn stub", "leg 0"):
            assert name not in text
    assert "33x33x10-cuboid_1" in "\n".join(message_texts(judge_requests[1]))
    assert SECRET not in all_files_text(out)
    assert (out / "llm" / "calls.jsonl").is_file()


@pytest.mark.timeout(900)
def test_interrupted_run_resumes(fake_openai, tmp_path: Path):
    good = json.dumps(giraffe_blocks(with_z=True))
    design = json.dumps(giraffe_blocks(with_z=False))
    state = {"judged": 0}

    def judge(request):
        state["judged"] += 1
        if state["judged"] == 2:  # the second Judge call hangs: the user presses Ctrl-C
            return Text(FEEDBACK, delay_s=30)
        return FEEDBACK

    fake_openai.default = by_temperature(
        {0.5: design, 0.25: good, 0.4: judge, 0.0: '{"winner": "A"}'}
    )
    out = tmp_path / "run"
    proc = run_cli(
        "giraffe",
        "--blocks",
        "giraffe",
        "--iterations",
        "2",
        "--out",
        str(out),
        url=fake_openai.url,
        # as at a terminal: Ctrl-C reaches it even when the suite was started where SIGINT is
        # ignored (a background job of a shell without job control), which children inherit
        preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL),
    )
    deadline = time.monotonic() + 600
    while state["judged"] < 2 and time.monotonic() < deadline and proc.poll() is None:
        time.sleep(0.2)
    proc.send_signal(signal.SIGINT)
    code, _, stderr = finish(proc, timeout=60)
    assert code == 130, stderr
    assert "--resume" in stderr
    assert (out / "iterations" / "00" / "iteration.json").is_file()
    assert not (out / "iterations" / "01" / "iteration.json").is_file()

    kept = [out / "iterations" / "00" / name for name in ("plan.json", "iteration.json")]
    before_files = [(p.stat().st_ino, p.stat().st_mtime_ns) for p in kept]
    before = len(fake_openai.requests)
    code, stdout, stderr = finish(run_cli("--resume", str(out), "--json", url=fake_openai.url))
    assert code == 0, stderr
    summary = json.loads(stdout)
    assert [it["index"] for it in summary["iterations"]] == [0, 1]
    # iteration 0 was not redone: its files are the ones written before the interruption
    # (the answer cache would hide a redo from a count of requests, not from the files)
    assert [(p.stat().st_ino, p.stat().st_mtime_ns) for p in kept] == before_files
    resumed = fake_openai.requests[before:]
    assert sum(1 for r in resumed if r.get("temperature") == 0.4) == 1  # iteration 1's Judge
    assert SECRET not in all_files_text(out)


@pytest.mark.timeout(600)
def test_a_judge_that_never_answers_json_fails_its_iterations_not_the_run(fake_openai, tmp_path):
    fake_openai.default = by_temperature(
        {
            0.5: json.dumps(giraffe_blocks(with_z=False)),
            0.25: json.dumps(giraffe_blocks(with_z=True)),
            0.4: "I like it a lot.",
            0.0: '{"winner": "A"}',
        }
    )
    out = tmp_path / "run"
    summary = run_giraffe(fake_openai.url, out, iterations=2)
    assert [it["feedback"] for it in summary["iterations"]] == [None, None]
    for index in (0, 1):
        meta = json.loads((out / "iterations" / f"{index:02d}" / "iteration.json").read_text())
        assert meta["failed"].startswith("judge failed")
    # three tries per Judge call: the answer and two re-asks with the error
    assert sum(1 for r in fake_openai.requests if r.get("temperature") == 0.4) == 6
