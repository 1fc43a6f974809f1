"""`idfra bloxnet` end to end: offline on giraffe, and with the LLM against a real local
Chat Completions server scripted by temperature (0.5 design, 0 correction and rating)."""

from __future__ import annotations

import json
import subprocess
from pathlib import Path

from tests.cli_runner import idfra, idfra_in_process
from tests.fake_openai_server import by_temperature, image_urls, last_user_text, message_texts
from tests.pipeline.test_run_llm import all_files_text, giraffe_blocks

SECRET = "sk-test-secret-bloxnet-0123456789"


def bloxnet(*args: str, api_key: str | None = None) -> subprocess.CompletedProcess:
    """`idfra bloxnet ARGS` through the CLI's entry point in this process (fast, and seen by
    mutation testing, which a child process is not)."""
    return idfra_in_process("bloxnet", *args, env={"OPENAI_API_KEY": api_key} if api_key else None)


def test_offline_giraffe_selects_a_stable_candidate(tmp_path: Path):
    out = tmp_path / "bx"
    done = bloxnet(
        "giraffe", "--blocks", "giraffe", "--agent", "offline", "-n", "3", "--out", str(out),
        "--json",
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    assert summary["agent"] == "offline" and summary["usage"] is None
    assert len(summary["candidates"]) == 3
    chosen = summary["candidates"][summary["selected_candidate"]]
    assert chosen["stable"] and chosen["missing_blocks"] == []
    for k in range(3):
        folder = out / "candidates" / f"{k:02d}"
        for name in ("plan.json", "check.json", "render.png", "rating.json"):
            assert (folder / name).is_file(), name
        assert json.loads((folder / "rating.json").read_text())["rated"] is False
    assert json.loads((out / "bloxnet.json").read_text()) == summary
    checked = idfra("check", str(out / "final_plan.json"), "-b", "giraffe", timeout=60)
    assert checked.returncode == 0, checked.stderr


def test_bad_block_set_is_one_line_exit_2(tmp_path: Path):
    done = bloxnet(
        "giraffe", "--blocks", "no-such-set", "--agent", "offline", "--out", str(tmp_path)
    )
    assert done.returncode == 2
    assert done.stderr.strip().count("\n") == 0 and "Traceback" not in done.stderr


def test_llm_without_a_server_is_exit_2(tmp_path: Path):
    done = bloxnet("giraffe", "--blocks", "giraffe", "--agent", "llm", "--out", str(tmp_path / "x"))
    assert done.returncode == 2
    assert "OPENAI_API_KEY" in done.stderr and not (tmp_path / "x").exists()


def positions(neck_x: float) -> str:
    blocks = giraffe_blocks(with_z=False)
    blocks[5]["position"]["x"] = neck_x  # 50: the neck's centre is past the body's edge (45)
    return json.dumps({"checks": [], "blocks": blocks})


def design_dialogue(plan: str) -> list[str]:
    return ["a giraffe: four legs, a body, a neck", "the plan", "the order", plan]


def rating_answers(request: dict) -> str:
    return RATINGS.pop(0) if "1 to 5" in last_user_text(request) else GUESSES


GUESSES = json.dumps({"description": "legs under a slab", "guesses": ["table", "giraffe"]})
RATINGS: list[str] = []


def is_correction(request: dict) -> bool:
    return "is unstable and falls" in "\n".join(message_texts(request))


def corrections_then_ratings(corrections: list[str]):
    """Temperature 0 serves the corrections (in order) and the rating stages."""
    queue = list(corrections)

    def reply(request: dict) -> str:
        if is_correction(request):
            return queue.pop(0) if len(queue) > 1 else queue[0]
        return rating_answers(request)

    return reply


def test_llm_baseline_corrects_rates_and_selects_the_stable_best_rated(fake_openai, tmp_path):
    unstable, stable = positions(50), positions(32.5)
    # candidate 0 falls and stays unstable through both corrections, though rated best
    RATINGS[:] = [json.dumps({"reason": r, "rating": n}) for r, n in (("a", 5), ("b", 3), ("c", 4))]
    fake_openai.default = by_temperature(
        {
            0.5: design_dialogue(unstable) + design_dialogue(stable) + design_dialogue(stable),
            # corrections run at 0 as in the release; each correction still falls
            0.0: corrections_then_ratings([positions(52), positions(55)]),
        }
    )
    out = tmp_path / "bx"
    done = bloxnet(
        "giraffe", "-b", "giraffe", "--agent", "llm", "--base-url", fake_openai.url,
        "-n", "3", "--out", str(out), "--json", api_key=SECRET,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    summary = json.loads(done.stdout)
    first, second, third = summary["candidates"]
    assert not first["stable"] and second["stable"] and third["stable"]
    assert [c["rating"] for c in summary["candidates"]] == [5, 3, 4]
    assert summary["selected_candidate"] == 2
    assert "highest rating 4" in summary["selection_reason"]
    assert json.loads((out / "final_plan.json").read_text())["blocks"][5]["position"]["x"] == 32.5

    corrections = [r for r in fake_openai.requests if is_correction(r)]
    assert all(r["temperature"] == 0.0 for r in corrections)
    assert len(corrections) == 2 == len(first["corrections"])
    fell = first["corrections"][0]["instability"]
    assert fell["name"] == "long neck" and fell["displacement_mm"] > 10
    text = "\n".join(message_texts(corrections[0]))
    assert 'block 6 "long neck" is unstable and falls' in text
    assert f"{fell['moved_mm'][0]:.2f} mm in x" in text
    assert len(image_urls(corrections[0])) == 2  # the front and side views, block in red
    rated = [
        r for r in fake_openai.requests if r.get("temperature") == 0.0 and not is_correction(r)
    ]
    assert len(rated) == 6 and all(len(image_urls(r)) == 1 for r in rated)
    assert json.loads((out / "candidates" / "00" / "rating.json").read_text())["guesses"] == [
        "table",
        "giraffe",
    ]
    assert summary["usage"]["calls"] == 3 * 4 + 2 + 6
    assert SECRET not in all_files_text(out)
    assert (out / "llm" / "calls.jsonl").is_file()


def test_every_candidate_is_its_own_design_sample(fake_openai, tmp_path: Path):
    """The Designer keys its calls alike; the cache must not replay candidate 0 for the rest."""
    RATINGS[:] = [json.dumps({"rating": 2})] * 3
    fake_openai.default = by_temperature({0.5: positions(32.5), 0.0: rating_answers})
    done = bloxnet(
        "giraffe", "-b", "giraffe", "--agent", "llm", "--base-url", fake_openai.url,
        "-n", "3", "--out", str(tmp_path / "bx"), "--json", api_key=SECRET,
    )  # fmt: skip
    assert done.returncode == 0, done.stderr
    assert sum(1 for r in fake_openai.requests if r.get("temperature") == 0.5) == 3 * 4
    summary = json.loads(done.stdout)
    assert summary["selected_candidate"] == 0  # all rated 2: the earliest wins
    assert "shared by candidates [0, 1, 2]" in summary["selection_reason"]
