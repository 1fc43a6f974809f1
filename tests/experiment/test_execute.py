"""`execute_task`, what every worker runs, on real run directories: its outcome, and the resume
branches of the runner (a complete task left alone, a partial IDfRA run finished after its last
complete iteration, a removed run directory and a previously failed task run again)."""

from __future__ import annotations

import json
import os
import shutil
import socket
from pathlib import Path
from typing import Any

import pytest

from idfra.experiment import parse_spec, plan_tasks, run_experiment
from idfra.experiment.tasks import TaskSettings, execute_task, is_complete
from tests.fake_openai_server import FakeOpenAIServer, Status, bloxnet_replies
from tests.small_set import small_set_file


def small_spec(folder: Path, **extra: Any) -> dict[str, Any]:
    blocks = small_set_file(folder)
    return {
        "targets": [{"target": "tower", "blocks": str(blocks)}],
        "runs": 1,
        "agent": "offline",
        "idfra": {"iterations": 3, "gif": False},
        "bloxnet": {"candidates": 1},
        **extra,
    }


def stamps(folder: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in sorted(folder.rglob("*")) if p.is_file()}


@pytest.mark.slow
def test_execute_task_runs_a_task_leaves_a_complete_one_alone_and_finishes_a_partial_one(
    tmp_path: Path,
):
    spec = parse_spec(small_spec(tmp_path, methods=["idfra"]))
    [task] = plan_tasks(spec)
    root = tmp_path / "exp"
    outcome = execute_task(task, TaskSettings.of(spec), root, None)
    assert (outcome.status, outcome.error, outcome.cost_usd) == ("completed", None, 0.0)
    assert (outcome.host, outcome.pid, outcome.node_id) == (socket.gethostname(), os.getpid(), None)
    assert is_complete(task, root)
    folder = task.run_dir(root)
    summary = json.loads((folder / "run.json").read_text())
    assert [i["index"] for i in summary["iterations"]] == [0, 1, 2]
    before = stamps(folder)
    again = execute_task(task, TaskSettings.of(spec), root, None)
    assert again.status == "completed" and stamps(folder) == before  # nothing redone
    # a worker lost during iteration 2: its summary, final plan and iteration 2 never written
    for name in ("run.json", "final_plan.json"):
        (folder / name).unlink()
    shutil.rmtree(folder / "iterations" / "02")
    kept = stamps(folder / "iterations")
    assert not is_complete(task, root)
    resumed = execute_task(task, TaskSettings.of(spec), root, None)
    assert resumed.status == "completed", resumed.error
    assert {p: s for p, s in stamps(folder / "iterations").items() if p in kept} == kept
    assert (folder / "iterations" / "02" / "iteration.json").is_file()
    summary = json.loads((folder / "run.json").read_text())
    assert [i["index"] for i in summary["iterations"]] == [0, 1, 2]


@pytest.mark.slow
def test_a_failing_task_is_an_outcome_and_a_new_command_runs_failed_and_removed_tasks_again(
    tmp_path: Path,
):
    root = tmp_path / "exp"
    with FakeOpenAIServer(default=Status(400, "the model is not served here")) as server:
        body = small_spec(tmp_path, methods=["bloxnet"], agent="llm", base_url=server.url,
                          model="gpt-4o", bloxnet={"candidates": 1, "corrections": 0})  # fmt: skip
        body["targets"] = ["giraffe"]
        spec = parse_spec(body)
        [task] = plan_tasks(spec)
        failed = execute_task(task, TaskSettings.of(spec), root, None)
        assert failed.status == "failed" and "HTTP 400" in (failed.error or "")
        assert failed.error.startswith("LLMError: ")  # type: ignore[union-attr]
        record = run_experiment(spec, root)
        [entry] = record.tasks
        assert (entry.status, entry.attempts) == ("failed", 2) and "HTTP 400" in entry.error  # type: ignore[operator]
        assert len(server.requests) == 3  # once by hand, twice by the runner (one retry)
        server.default = bloxnet_replies
        lines: list[str] = []
        record = run_experiment(spec, root, say=lines.append)
        [entry] = record.tasks
        assert (entry.status, entry.attempts, entry.error) == ("completed", 1, None)
        assert entry.cost_usd > 0 and lines == []  # nothing was complete before
        paid = len(server.requests)
        assert paid == 3 + 6  # the run's 4 design calls, guesses and rating
        # its run directory removed: the record says completed, the runner runs it again
        shutil.rmtree(task.run_dir(root))
        record = run_experiment(spec, root, say=lines.append)
        assert record.tasks[0].status == "completed" and is_complete(task, root)
        assert len(server.requests) == paid + 6 and lines == []
        # complete on disk: skipped, nothing asked
        run_experiment(spec, root, say=lines.append)
        assert lines == ["1 of 1 tasks already complete: skipped"]
        assert len(server.requests) == paid + 6
