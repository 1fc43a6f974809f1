"""``idfra experiment`` through the command line: bad specs exit 2 naming the key before any
task starts; an offline experiment on two worker processes; resuming after a kill."""

from __future__ import annotations

import filecmp
import json
import os
import signal
import subprocess
import time
import tomllib
from pathlib import Path

import pytest

from tests.cli_runner import clean_env, idfra_command
from tests.cli_runner import idfra_in_process as idfra
from tests.evaluation.helpers import one_error_line
from tests.small_set import small_set_file


def write_spec(folder: Path, body: str) -> Path:
    """A spec whose targets use a three-block set (fast robot builds)."""
    blocks = small_set_file(folder)
    path = folder / "exp.toml"
    path.write_text(body.replace("SMALL", json.dumps(str(blocks))))
    return path


OFFLINE = """
name = "cli"
targets = [{target = "tower", blocks = SMALL}, {target = "table", blocks = SMALL}]
runs = 2
agent = "offline"
[idfra]
iterations = 2
gif = false
[bloxnet]
candidates = 2
corrections = 1
[recognition]
n = [5]
[feasibility]
targets = ["tower"]
trials = 1
"""


def test_init_prints_valid_specs():
    small, paper = idfra("experiment", "init"), idfra("experiment", "init", "--paper")
    assert small.returncode == 0 == paper.returncode
    assert tomllib.loads(small.stdout)["agent"] == "offline"
    assert tomllib.loads(paper.stdout)["targets"] == "paper"


@pytest.mark.parametrize(
    ("replace", "by", "expected"),
    [
        (
            '{target = "table", blocks = SMALL}',
            '{target = "unicorn", blocks = "nope"}',
            "targets[1].blocks: unknown block set",
        ),
        ("n = [5]", "n = [5, 400]", "recognition.n[1]: N = 400"),
        ("runs = 2", "runs = 0", "runs: Input should be greater than or equal to 1"),
        ('agent = "offline"', 'agent = "llm"', 'agent: "llm" needs a model server'),
        ("runs = 2", "runz = 2", "runz: unknown key"),
        ("runs = 2", "runs = 2\nseed = -1", "seed: must be at least 0 and below 2**32, got -1"),
        (
            'agent = "offline"',
            'agent = "llm"\nbase_url = "file:///etc/passwd"',
            "base_url: must be an http:// or https:// URL, got 'file:///etc/passwd'",
        ),
        ("trials = 1", 'trials = 1\n[iterations]\njudge = "manual:gone.csv"', "gone.csv (No such"),
    ],
)
def test_bad_spec_exits_2_with_one_line_naming_the_key(tmp_path, replace, by, expected):
    spec = write_spec(tmp_path, OFFLINE.replace(replace, by))
    out = tmp_path / "exp"
    line = one_error_line(idfra("experiment", "run", str(spec), "--out", str(out)))
    assert expected in line
    assert not out.exists()  # nothing started


def test_dry_run_lists_the_tasks_and_the_estimate_and_starts_nothing(tmp_path):
    spec = write_spec(tmp_path, OFFLINE)
    out = tmp_path / "exp"
    done = idfra("experiment", "run", str(spec), "--out", str(out), "--dry-run", "--json")
    assert done.returncode == 0, done.stderr
    plan = json.loads(done.stdout)
    assert [t["run_dir"] for t in plan["tasks"]][:3] == [
        "runs/idfra/tower/0", "runs/idfra/tower/1", "runs/idfra/table/0",
    ]  # fmt: skip
    assert len(plan["tasks"]) == 8 and plan["estimate"]["calls"] == 0
    assert not out.exists()


@pytest.mark.parametrize(
    ("data", "words"),
    [
        (b"runs = " + b"[" * 5000 + b"]" * 5000, "not valid TOML (nested too deeply)"),
        (b"seed = " + b"7" * 5000, "a number with 5000 digits is too long"),
        (b'name = "caf\xe9"', "not UTF-8 text"),
    ],
)
def test_a_damaged_spec_file_exits_2_with_one_line_naming_it(tmp_path, data, words):
    spec = tmp_path / "exp.toml"
    spec.write_bytes(data)
    line = one_error_line(idfra("experiment", "run", str(spec), "--out", str(tmp_path / "o")))
    assert line.startswith(f"error: {spec}: ") and words in line


def test_dry_run_of_an_llm_spec_estimates_without_a_key(tmp_path):
    from idfra.experiment import estimate, load_spec

    spec = write_spec(tmp_path, OFFLINE.replace('agent = "offline"', 'agent = "llm"'))
    out = tmp_path / "exp"
    done = idfra("experiment", "run", str(spec), "--out", str(out), "--dry-run", "--json")
    assert done.returncode == 0, done.stderr
    expected = estimate(load_spec(spec), evaluator=False).to_json()
    assert json.loads(done.stdout)["estimate"] == expected and expected["calls"] > 0
    assert not out.exists()
    text = idfra("experiment", "run", str(spec), "--out", str(out), "--dry-run")
    assert text.returncode == 0 and "Table I: not assessed" in text.stdout
    refused = idfra("experiment", "run", str(spec), "--out", str(out))  # a real run needs one
    assert 'agent: "llm" needs a model server' in one_error_line(refused)


def test_evaluate_works_from_any_directory_with_a_spec_of_relative_paths(tmp_path, monkeypatch):
    from idfra.experiment import load_spec
    from idfra.experiment.record import spec_json
    from tests.experiment.helpers import experiment_dir

    folder = tmp_path / "specs"
    folder.mkdir()
    small_set_file(folder)
    rows = ["target,run,i,j,winner", "tower,0,0,1,1"]
    (folder / "verdicts.csv").write_text("\n".join(rows) + "\n")
    (folder / "exp.toml").write_text(
        'targets = [{target = "tower", blocks = "small.json"}]\nruns = 1\nagent = "offline"\n'
        '[recognition]\nn = [5]\n[iterations]\njudge = "manual:verdicts.csv"\n'
    )
    monkeypatch.chdir(tmp_path)
    spec = spec_json(load_spec(Path("specs/exp.toml")))
    experiment_dir(tmp_path / "exp", spec, [(0, True, True), (0, True, True)])
    (tmp_path / "elsewhere").mkdir()
    monkeypatch.chdir(tmp_path / "elsewhere")
    done = idfra("experiment", "evaluate", "../exp", "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout)["fig5"] == {"iterations": [1], "mean": [1.0], "std": [0.0]}


def experiment_process(*args: str) -> list[str]:
    return idfra_command("experiment", *args)


@pytest.mark.slow
def test_offline_experiment_on_two_worker_processes(tmp_path: Path):
    spec = write_spec(tmp_path, OFFLINE)
    out = tmp_path / "exp"
    done = subprocess.run(
        experiment_process("run", str(spec), "--out", str(out), "--workers", "2", "--json"),
        capture_output=True, text=True, timeout=400, env=clean_env(),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    summary = json.loads(done.stdout)
    assert summary == json.loads((out / "results" / "summary.json").read_text())
    assert summary["tasks"] == {"total": 8, "completed": 8, "failed": 0}
    record = json.loads((out / "experiment.json").read_text())
    assert record["spec"]["name"] == "cli"
    pids = set()
    for task in record["tasks"]:
        assert task["status"] == "completed" and task["attempts"] == 1, task
        assert set(task) >= {"method", "target", "run", "seed", "status", "seconds", "worker",
                             "cost_usd", "run_dir"}  # fmt: skip
        folder = out / task["run_dir"]
        assert (folder / ("run.json" if task["method"] == "idfra" else "bloxnet.json")).is_file()
        assert (folder / "final_plan.json").is_file()
        pids.add(task["worker"]["pid"])
    assert len(pids) == 2  # two worker processes, neither of them the driver
    for pid in pids:  # the workers were stopped at the end
        with pytest.raises(ProcessLookupError):
            os.kill(pid, 0)
    assert {(r["method"], r["target"]) for r in summary["table2"]} == {
        ("idfra", "tower"), ("bloxnet", "tower"),
    }  # fmt: skip
    assert summary["fig5"]["iterations"] == [1] and summary["table1"] == []
    results = out / "results"
    assert "not assessed" in (results / "table1.md").read_text()
    assert len((results / "fig5.csv").read_text().splitlines()) == 1 + 2 * 2
    # one pair per (target, run); a pair whose two renders are byte-identical (with three blocks
    # both methods may build the same plan) is left out of the survey
    renders = results / "renders"
    identical = sum(
        filecmp.cmp(renders / "idfra" / t / f"{r}.png", renders / "bloxnet" / t / f"{r}.png", False)
        for t in ("tower", "table")
        for r in (0, 1)
    )
    served = json.loads((results / "survey" / "pairs.json").read_text())["pairs"]
    assert len(served) == 4 - identical
    assert done.stderr.count("renders are byte-identical") == identical  # said under --json too
    assert "done: " not in done.stderr and "tasks" not in done.stderr  # --json: quiet


def test_evaluate_prints_exactly_the_summary_and_refuses_a_non_experiment(tmp_path: Path):
    from tests.experiment.helpers import experiment_dir

    spec = {"targets": [{"target": "Zebra", "blocks": "giraffe"}], "runs": 1,
            "agent": "offline", "recognition": {"n": [5]}}  # fmt: skip
    root = experiment_dir(tmp_path / "exp", spec, [(0, True, True), (0, False, True)])
    done = idfra("experiment", "evaluate", str(root), "--json")
    assert done.returncode == 0, done.stderr
    assert json.loads(done.stdout) == json.loads((root / "results" / "summary.json").read_text())
    assert json.loads(done.stdout)["fig5"] == {"iterations": [1], "mean": [0.0], "std": [0.0]}
    line = one_error_line(idfra("experiment", "evaluate", str(tmp_path)))
    assert "not an experiment directory (no experiment.json)" in line


RESUME = """
name = "resume"
targets = [{target = "tower", blocks = SMALL}]
runs = 2
agent = "offline"
[idfra]
iterations = 3
gif = false
[bloxnet]
candidates = 1
[recognition]
n = [5]
[feasibility]
targets = []
"""


@pytest.mark.slow
def test_a_killed_experiment_resumes_without_redoing_complete_work(tmp_path: Path):
    spec = write_spec(tmp_path, RESUME)
    out = tmp_path / "exp"
    first = out / "runs" / "idfra" / "tower" / "0"
    partial = out / "runs" / "idfra" / "tower" / "1" / "iterations" / "00" / "iteration.json"
    process = subprocess.Popen(
        experiment_process("run", str(spec), "--out", str(out), "--workers", "1"),
        stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, env=clean_env(),
        start_new_session=True,
    )  # fmt: skip
    try:
        deadline = time.monotonic() + 240
        while not ((first / "run.json").is_file() and partial.is_file()):
            assert process.poll() is None, "the experiment ended before it could be killed"
            assert time.monotonic() < deadline, "no task completed in time"
            time.sleep(0.1)
    finally:
        os.killpg(process.pid, signal.SIGKILL)
        process.wait(timeout=30)
    assert (
        not (out / "runs" / "idfra" / "tower" / "1" / "run.json").is_file()
        or not (out / "runs" / "idfra" / "tower" / "1" / "final_plan.json").is_file()
    )
    done_files = sorted(p for p in first.rglob("*") if p.is_file())
    stamps = {p: p.stat().st_mtime_ns for p in [*done_files, partial]}
    done = subprocess.run(
        experiment_process("run", str(spec), "--out", str(out), "--workers", "1"),
        capture_output=True, text=True, timeout=300, env=clean_env(),
    )  # fmt: skip
    assert done.returncode == 0, done.stderr[-3000:]
    assert "1 of 4 tasks already complete: skipped" in done.stderr
    assert done.stderr.count("done: ") == 3 and "4/4" in done.stderr  # a line each, the bar
    assert {p: p.stat().st_mtime_ns for p in stamps} == stamps  # nothing complete was redone
    record = json.loads((out / "experiment.json").read_text())
    assert [t["status"] for t in record["tasks"]] == ["completed"] * 4
    resumed = json.loads((out / "runs" / "idfra" / "tower" / "1" / "run.json").read_text())
    assert [i["index"] for i in resumed["iterations"]] == [0, 1, 2]


COSTLY = """
name = "capped"
targets = ["giraffe"]
methods = ["bloxnet"]
runs = 2
agent = "llm"
model = "gpt-4o"
base_url = "URL"
max_concurrent_requests = 1
max_cost_usd = CAP
[bloxnet]
candidates = 1
corrections = 0
[recognition]
n = [5]
trials = 1
[feasibility]
targets = []
"""


@pytest.mark.slow
def test_the_cost_guard_stops_with_exit_1_and_a_higher_cap_resumes(tmp_path: Path):
    from tests.cli_runner import idfra as idfra_process
    from tests.fake_openai_server import FakeOpenAIServer, bloxnet_replies

    out = tmp_path / "exp"
    with FakeOpenAIServer(default=bloxnet_replies) as server:
        spec = tmp_path / "capped.toml"
        spec.write_text(COSTLY.replace("URL", server.url).replace("CAP", "0.000001"))
        stopped = idfra_process("experiment", "run", str(spec), "--out", str(out), timeout=300)
        assert stopped.returncode == 1, stopped.stderr[-3000:]
        assert "Traceback" not in stopped.stderr
        last = stopped.stderr.strip().splitlines()[-1]
        assert "max_cost_usd $1e-06 reached" in last and "1 of 2 tasks not started" in last
        assert "raise max_cost_usd in the spec and rerun the command" in last
        assert len(server.requests) == 6  # one task: 4 design calls, guesses, rating
        record = json.loads((out / "experiment.json").read_text())
        assert [t["status"] for t in record["tasks"]] == ["completed", "pending"]
        assert not (out / "results").exists()  # not evaluated
        spec.write_text(COSTLY.replace("URL", server.url).replace("CAP", "100.0"))
        resumed = idfra_process("experiment", "run", str(spec), "--out", str(out), timeout=300)
        assert resumed.returncode == 0, resumed.stderr[-3000:]
        assert "1 of 2 tasks already complete: skipped" in resumed.stderr
        assert len(server.requests) == 6 + 6 + 2  # the second task, then Table I's rankings
    record = json.loads((out / "experiment.json").read_text())
    assert [t["status"] for t in record["tasks"]] == ["completed", "completed"]
    assert record["spec"]["max_cost_usd"] == 100.0
