"""The whole loop with the offline agents and the real robot (what `make demo` runs)."""

import json
from functools import partial
from pathlib import Path

from tests.cli_runner import idfra as run_idfra
from tests.shared_runs import SMALL_RUN_TARGET, FinishedRun, copy_of
from tests.small_set import small_set_file

idfra = partial(run_idfra, timeout=600)


def test_offline_run_writes_the_run_directory(offline_two_iterations: FinishedRun):
    # `idfra run tower --blocks small.json --iterations 2 --no-gif --json`, made once a session
    result, out = offline_two_iterations, offline_two_iterations.run
    assert result.returncode == 0, result.stderr
    summary = json.loads(result.stdout)
    assert summary == json.loads((out / "run.json").read_text())
    assert summary["agent"] == "offline" and summary["target"] == SMALL_RUN_TARGET
    assert [it["index"] for it in summary["iterations"]] == [0, 1]
    assert set(summary) == {
        "target",
        "blockset",
        "agent",
        "model",
        "seed",
        "iterations",
        "selected_iteration",
        "final_plan",
        "usage",
        "stop",
    }
    chosen = summary["iterations"][summary["selected_iteration"]]
    assert chosen["missing_blocks"] == [] and chosen["stable"] is True
    for it in summary["iterations"]:
        folder = out / "iterations" / f"{it['index']:02d}"
        for name in ("plan.json", "check.json", "execution.json", "render.png", "feedback.json"):
            assert (folder / name).is_file(), name
        assert (out / it["plan"]).is_file()
        feedback = json.loads((out / it["feedback"]).read_text())
        assert "rule-based proxy" in feedback["resemblance"].lower()
        assert 0.0 <= feedback["shape_score"] <= 1.0 and "parts" in feedback["shape_breakdown"]
    final = json.loads((out / "final_plan.json").read_text())
    assert final == json.loads((out / chosen["plan"]).read_text())
    assert len(final["blocks"]) == 3  # every block of the three-block set
    assert summary["usage"]["calls"] == 0


def test_llm_agent_without_configuration_exits_two(tmp_path: Path):
    result = idfra(
        "run", "giraffe", "--blocks", "giraffe", "--agent", "llm", "--out", str(tmp_path / "r")
    )
    assert result.returncode == 2
    assert "OPENAI_API_KEY" in result.stderr and "Traceback" not in result.stderr


def test_unknown_block_set_exits_two(tmp_path: Path):
    result = idfra("run", "giraffe", "--blocks", "nonexistent", "--out", str(tmp_path / "r"))
    assert result.returncode == 2 and "nonexistent" in result.stderr


def test_resume_of_a_finished_offline_run_adds_iterations(
    offline_two_iterations: FinishedRun, tmp_path: Path
):
    out = copy_of(offline_two_iterations.run, tmp_path)  # a finished two-iteration run
    kept = [
        out / "iterations" / f"{index:02d}" / name
        for index in (0, 1)
        for name in ("plan.json", "iteration.json")
    ]
    before = [(p.stat().st_ino, p.stat().st_mtime_ns) for p in kept]
    again = idfra("run", "--resume", str(out), "--iterations", "3", "--json")
    assert "Traceback" not in again.stderr
    summary = json.loads(again.stdout)
    assert again.returncode == _verdict_code(summary), again.stderr
    assert [it["index"] for it in summary["iterations"]] == [0, 1, 2]
    assert summary["stop"] == {
        "reason": "completed the 3 iterations asked for",
        "iterations_run": 3,
    }
    # the finished iterations were kept as they were, not redone (a rewrite replaces the file)
    assert [(p.stat().st_ino, p.stat().st_mtime_ns) for p in kept] == before


def _verdict_code(summary: dict) -> int:
    """The exit code a finished run owes: 0 when its selected plan is complete and stable."""
    chosen = summary["iterations"][summary["selected_iteration"]]
    return 0 if not chosen["missing_blocks"] and chosen["stable"] else 1


def test_config_file_sets_defaults_and_the_environment_overrides_it(tmp_path: Path):
    config = tmp_path / "idfra.toml"
    config.write_text('[run]\niterations = 3\nagent = "offline"\ngif = false\n')
    out = tmp_path / "run"
    result = idfra(
        "--config",
        str(config),
        "run",
        SMALL_RUN_TARGET,
        "--blocks",
        str(small_set_file(tmp_path)),
        "--out",
        str(out),
        "--json",
        env={"IDFRA_ITERATIONS": "1"},
    )
    assert result.returncode == 0, result.stderr
    assert len(json.loads(result.stdout)["iterations"]) == 1  # environment beats the file
    assert not list(out.rglob("*.gif"))  # the file's gif = false held


def test_config_file_with_an_unknown_option_exits_two(tmp_path: Path):
    config = tmp_path / "idfra.toml"
    config.write_text("[run]\nitertions = 3\n")
    result = idfra("--config", str(config), "run", "giraffe", "--blocks", "giraffe")
    assert result.returncode == 2 and "itertions" in result.stderr
    assert "Traceback" not in result.stderr
