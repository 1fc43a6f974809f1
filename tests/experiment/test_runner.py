"""The runner: a failure is retried once, then recorded, and the experiment goes on."""

from __future__ import annotations

import json
from pathlib import Path

from idfra.experiment import parse_spec, run_experiment
from idfra.experiment.backends import Submission
from idfra.experiment.runner import ProgressSink
from idfra.experiment.tasks import TaskOutcome


class ScriptedBackend:
    """Outcomes per task key, one per attempt, in order."""

    def __init__(
        self, script: dict[str, list[str]], *, capacity: int = 64, cost_usd: float = 0.25
    ) -> None:
        self.script = script
        self.slots = capacity
        self.cost_usd = cost_usd
        self.queue: list[Submission] = []
        self.attempts: list[tuple[str, int]] = []
        self.closed = False
        self.limiter = None
        self.started_s = 0.0

    def submit(self, submission: Submission) -> None:
        self.queue.append(submission)

    def next_finished(self) -> tuple[Submission, TaskOutcome]:
        submission = self.queue.pop(0)
        self.attempts.append((submission.task.key, submission.attempt))
        status = self.script[submission.task.key].pop(0)
        error = None if status == "completed" else f"boom {submission.attempt}"
        outcome = TaskOutcome(status, 1.5, "host-a", 42, self.cost_usd, error, node_id="n1")  # type: ignore[arg-type]
        return submission, outcome

    def pending(self) -> int:
        return len(self.queue)

    def capacity(self) -> int:
        return self.slots

    def close(self) -> None:
        self.closed = True


class Lines(ProgressSink):
    def __init__(self) -> None:
        self.lines: list[str] = []
        self.advanced = 0

    def finished(self, line: str) -> None:
        self.lines.append(line)

    def advance(self) -> None:
        self.advanced += 1


def test_a_failed_task_is_retried_once_then_recorded_and_the_rest_goes_on(tmp_path: Path):
    spec = parse_spec({"targets": ["giraffe"], "runs": 1, "agent": "offline"})
    backend = ScriptedBackend(
        {"idfra/giraffe/0": ["failed", "completed"], "bloxnet/giraffe/0": ["failed", "failed"]}
    )
    sink = Lines()
    record = run_experiment(spec, tmp_path, backend=backend, progress=sink)  # type: ignore[arg-type]
    assert backend.attempts == [
        ("idfra/giraffe/0", 1),
        ("bloxnet/giraffe/0", 1),
        ("idfra/giraffe/0", 2),
        ("bloxnet/giraffe/0", 2),
    ]
    assert backend.closed and sink.advanced == 2
    saved = json.loads((tmp_path / "experiment.json").read_text())
    assert saved == record.model_dump(mode="json")
    idfra, bloxnet = saved["tasks"]
    assert idfra["status"] == "completed" and idfra["attempts"] == 2 and idfra["error"] is None
    assert idfra["worker"] == {"host": "host-a", "pid": 42, "max_rss_mb": None, "node_id": "n1"}
    assert idfra["cost_usd"] == 0.25
    assert idfra["run_dir"] == "runs/idfra/giraffe/0" and idfra["seconds"] == 1.5
    assert bloxnet["status"] == "failed" and bloxnet["error"] == "boom 2"
    assert sum("retrying" in line for line in sink.lines) == 2


def test_another_spec_in_the_same_directory_is_refused(tmp_path: Path):
    import pytest

    from idfra.errors import InputError

    spec = parse_spec({"targets": ["giraffe"], "runs": 1, "agent": "offline"})
    run_experiment(spec, tmp_path, backend=ScriptedBackend(  # type: ignore[arg-type]
        {"idfra/giraffe/0": ["completed"], "bloxnet/giraffe/0": ["completed"]}
    ))  # fmt: skip
    other = parse_spec({"targets": ["giraffe"], "runs": 2, "agent": "offline"})
    with pytest.raises(InputError, match=r"another spec \(differs in: runs\)"):
        run_experiment(other, tmp_path, backend=ScriptedBackend({}))  # type: ignore[arg-type]


def test_address_forms_are_checked_before_anything_starts():
    import pytest

    from idfra.errors import InputError
    from idfra.experiment.runner import check_address

    for good in (None, "auto", "ray://10.0.0.5:10001", "head-node:6379"):
        check_address(good)
    with pytest.raises(InputError, match=r"--address must be auto, ray://HOST:PORT"):
        check_address("ray:/head")


def test_the_cost_guard_starts_no_task_once_spend_and_in_flight_estimates_reach_the_cap(
    tmp_path: Path,
):
    import pytest

    from idfra.experiment.budget import BudgetReached, task_estimates_usd

    body = {"targets": ["giraffe", "house"], "methods": ["idfra"], "runs": 2, "agent": "llm",
            "base_url": "http://127.0.0.1:9/v1", "model": "gpt-4o",
            "idfra": {"iterations": 2}}  # fmt: skip
    each = task_estimates_usd(parse_spec(body))["idfra"]
    assert each > 0
    keys = ["idfra/giraffe/0", "idfra/giraffe/1", "idfra/house/0", "idfra/house/1"]
    # every task costs its estimate; two run at once; the cap is 2.5 tasks' worth:
    # 1 starts (0 + 0), 2 starts (0 + 1 in flight), 1 ends, 3 starts (1 spent + 1 in flight),
    # 2 ends; 4 waits (2 spent + 1 in flight = 3 >= 2.5); 3 ends: 3 spent, 4 never starts
    backend = ScriptedBackend({k: ["completed"] for k in keys}, capacity=2, cost_usd=each)
    capped = parse_spec({**body, "max_cost_usd": 2.5 * each})
    with pytest.raises(BudgetReached, match=r"1 of 4 tasks not started; raise max_cost_usd"):
        run_experiment(capped, tmp_path, backend=backend)  # type: ignore[arg-type]
    assert backend.attempts == [(k, 1) for k in keys[:3]] and backend.closed
    saved = json.loads((tmp_path / "experiment.json").read_text())
    assert [t["status"] for t in saved["tasks"]] == ["completed"] * 3 + ["pending"]
    assert saved["spec"]["max_cost_usd"] == 2.5 * each
    # a higher cap resumes the same experiment: only the held-back task runs (the scripted
    # tasks left no run directories: they are made here, as a real worker would have)
    from idfra.experiment import plan_tasks
    from tests.experiment.helpers import idfra_run

    for task in plan_tasks(capped)[:3]:
        idfra_run(task.run_dir(tmp_path), task.target, task.blocks, [(0, True, True)])
    again = ScriptedBackend({k: ["completed"] for k in keys}, capacity=2, cost_usd=each)
    record = run_experiment(
        parse_spec({**body, "max_cost_usd": 10 * each}),
        tmp_path,
        backend=again,  # type: ignore[arg-type]
    )
    assert again.attempts == [(keys[3], 1)]
    assert [t.status for t in record.tasks] == ["completed"] * 4
    assert json.loads((tmp_path / "experiment.json").read_text())["spec"]["max_cost_usd"] == (
        10 * each
    )
    # without a cap every task starts at once
    free = ScriptedBackend({k: ["completed"] for k in keys}, capacity=2, cost_usd=each)
    run_experiment(parse_spec(body), tmp_path / "free", backend=free)  # type: ignore[arg-type]
    assert free.attempts == [(k, 1) for k in keys]


def test_the_task_estimates_split_the_spec_estimate_by_method():
    from idfra.experiment import estimate
    from idfra.experiment.budget import task_estimates_usd

    spec = parse_spec({"targets": ["giraffe", "house"], "runs": 3, "agent": "llm",
                       "base_url": "http://127.0.0.1:9/v1", "model": "gpt-4o"})  # fmt: skip
    each = task_estimates_usd(spec)
    total = estimate(spec, evaluator=False).cost_usd
    assert each["idfra"] > 0 and each["bloxnet"] > 0
    assert round(6 * (each["idfra"] + each["bloxnet"]), 2) == total
    offline = task_estimates_usd(parse_spec({"targets": ["giraffe"], "agent": "offline"}))
    assert offline == {"idfra": 0.0, "bloxnet": 0.0}


def test_llm_tasks_start_longest_chain_of_answers_first_and_offline_ones_in_spec_order(
    tmp_path: Path,
):
    from idfra.experiment.estimate import serial_answers

    body = {"targets": ["giraffe", "bridge"], "runs": 1, "methods": ["bloxnet", "idfra"]}
    llm = parse_spec({**body, "agent": "llm", "idfra": {"iterations": 3}})
    # design 4, two later iterations of judge + 3 replan stages, the last judge, 2 rounds
    assert serial_answers(llm, "idfra") == 4 + 2 * 4 + 1 + 2
    assert serial_answers(llm, "bloxnet") == 4 + 2 + 2  # design, 2 corrections, rating
    rounds = {n: serial_answers(parse_spec({**body, "idfra": {"iterations": n}}), "idfra") - (
        4 + (n - 1) * 4 + 1) for n in (1, 2, 4, 5, 10)}  # fmt: skip
    assert rounds == {1: 0, 2: 1, 4: 2, 5: 3, 10: 4}  # knockout rounds of n candidates
    keys = ["idfra/giraffe/0", "idfra/bridge/0", "bloxnet/giraffe/0", "bloxnet/bridge/0"]
    backend = ScriptedBackend({k: ["completed"] for k in keys})
    run_experiment(llm, tmp_path / "llm", backend=backend)  # type: ignore[arg-type]
    assert backend.attempts == [(k, 1) for k in keys]
    # one iteration: 4 + 1 + 0 rounds = 5 answers, below Blox-Net's 4 + 5 + 2
    short = parse_spec(
        {**body, "agent": "llm", "idfra": {"iterations": 1}, "bloxnet": {"corrections": 5}}
    )
    assert serial_answers(short, "idfra") == 5 and serial_answers(short, "bloxnet") == 11
    backend = ScriptedBackend({k: ["completed"] for k in keys})
    run_experiment(short, tmp_path / "short", backend=backend)  # type: ignore[arg-type]
    assert backend.attempts == [(k, 1) for k in keys[2:] + keys[:2]]
    offline = parse_spec({**body, "agent": "offline"})
    backend = ScriptedBackend({k: ["completed"] for k in keys})
    run_experiment(offline, tmp_path / "offline", backend=backend)  # type: ignore[arg-type]
    assert backend.attempts == [(k, 1) for k in keys[2:] + keys[:2]]
