"""Tasks in this process, without a real build: their keys, folders and seeds, when a run
directory is complete, what a run's model calls cost, and `execute_task`'s outcome for a
complete task, an expected error, an unexpected one, a run that left no final plan, and a
partial run resumed from its own config."""

from __future__ import annotations

import json
import os
import re
import resource
import socket
import time
from collections.abc import Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import Any

from idfra.experiment import parse_spec, plan_tasks
from idfra.experiment.tasks import (
    Task,
    TaskSettings,
    execute_task,
    is_complete,
    peak_rss_mb,
    run_cost_usd,
    task_seed,
)
from idfra.llm import read_transcript
from tests.experiment.helpers import bloxnet_run, idfra_run
from tests.fake_openai_server import FakeOpenAIServer, Status

# a base URL and model an offline run must not record
OFFLINE = TaskSettings("offline", "gpt-4o", "http://127.0.0.1:9/v1", 0, False, 0, 0)


def stamps(folder: Path) -> dict[Path, int]:
    return {p: p.stat().st_mtime_ns for p in sorted(folder.rglob("*")) if p.is_file()}


def transcript(folder: Path, entries: list[dict[str, Any]]) -> None:
    (folder / "llm").mkdir(parents=True, exist_ok=True)
    text = "".join(json.dumps(e) + "\n" for e in entries)
    (folder / "llm" / "calls.jsonl").write_text(text)


class CountingSlots:
    """A request limiter that counts the slots held."""

    def __init__(self) -> None:
        self.held = 0

    @contextmanager
    def slot(self) -> Iterator[None]:
        self.held += 1
        yield


def test_a_tasks_key_and_folder_come_from_its_method_target_slug_and_run(tmp_path: Path):
    task = Task("bloxnet", "Taj Mahal's", "tajmahal", 3, 7)
    assert task.key == "bloxnet/taj-mahal-s/3"
    assert task.run_dir(tmp_path) == tmp_path / "runs" / "bloxnet" / "taj-mahal-s" / "3"
    assert Task("idfra", "!!", "giraffe", 0, 7).key == "idfra/run/0"


def test_task_seeds_are_fixed_by_the_spec_seed_the_target_slug_and_the_run():
    assert task_seed(0, "giraffe", 0) == 1130050361
    assert task_seed(0, "giraffe", 1) == 934942917
    assert task_seed(1, "giraffe", 0) == 1969233732
    assert task_seed(2, "giraffe", 0) == 196898630
    assert task_seed(0, "house", 0) == 2039002851
    assert task_seed(0, "Giraffe!", 0) == task_seed(0, "giraffe", 0)  # the same slug


def test_tasks_are_planned_by_method_then_target_then_run_sharing_seeds():
    spec = parse_spec({"targets": ["giraffe", "house"], "runs": 2, "agent": "offline"})
    planned = [(t.method, t.target, t.blocks, t.run, t.seed) for t in plan_tasks(spec)]
    runs = [
        ("giraffe", "giraffe", 0, 1130050361),
        ("giraffe", "giraffe", 1, 934942917),
        ("house", "house", 0, 2039002851),
        ("house", "house", 1, 1198716686),
    ]
    assert planned == [(m, t, b, r, s) for m in ("idfra", "bloxnet") for t, b, r, s in runs]


def test_task_settings_are_the_specs_model_and_method_settings():
    url = "http://127.0.0.1:9/v1"
    spec = parse_spec({"targets": ["giraffe"], "agent": "llm", "model": "m-1", "base_url": url,
                       "idfra": {"iterations": 4, "gif": False},
                       "bloxnet": {"candidates": 3, "corrections": 1}})  # fmt: skip
    assert TaskSettings.of(spec) == TaskSettings("llm", "m-1", url, 4, False, 3, 1)


def test_a_run_directory_is_complete_with_its_summary_and_final_plan(tmp_path: Path):
    idfra = Task("idfra", "giraffe", "giraffe", 0, 1)
    bloxnet = Task("bloxnet", "giraffe", "giraffe", 0, 1)
    assert not is_complete(idfra, tmp_path) and not is_complete(bloxnet, tmp_path)
    idfra_run(idfra.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    bloxnet_run(bloxnet.run_dir(tmp_path), "giraffe", "giraffe")
    assert is_complete(idfra, tmp_path) and is_complete(bloxnet, tmp_path)
    # each method's summary is its own: the other method's run in its folder does not count
    other = tmp_path / "other"
    idfra_run(bloxnet.run_dir(other), "giraffe", "giraffe", [(0, True, True)])
    bloxnet_run(idfra.run_dir(other), "giraffe", "giraffe")
    assert not is_complete(idfra, other) and not is_complete(bloxnet, other)
    for task in (idfra, bloxnet):
        (task.run_dir(tmp_path) / "final_plan.json").unlink()
        assert not is_complete(task, tmp_path)
    bloxnet_run(bloxnet.run_dir(tmp_path), "giraffe", "giraffe")
    (bloxnet.run_dir(tmp_path) / "bloxnet.json").write_text("{not json")  # cut by a crash
    assert not is_complete(bloxnet, tmp_path)
    idfra_run(idfra.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    (idfra.run_dir(tmp_path) / "run.json").unlink()
    assert not is_complete(idfra, tmp_path)


def test_a_selection_of_none_is_not_complete(tmp_path: Path):
    idfra = Task("idfra", "giraffe", "giraffe", 0, 1)
    bloxnet = Task("bloxnet", "giraffe", "giraffe", 0, 1)
    idfra_run(idfra.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    bloxnet_run(bloxnet.run_dir(tmp_path), "giraffe", "giraffe")
    for task, summary, key in ((idfra, "run.json", "selected_iteration"),
                               (bloxnet, "bloxnet.json", "selected_candidate")):  # fmt: skip
        path = task.run_dir(tmp_path) / summary
        path.write_text(json.dumps({**json.loads(path.read_text()), key: None}))
        assert not is_complete(task, tmp_path)


def test_a_runs_cost_is_its_paid_calls_rounded_to_a_millionth_of_a_dollar(tmp_path: Path):
    assert run_cost_usd(tmp_path) == 0.0  # no llm/ folder
    transcript(tmp_path, [
        {"usage": {"cost_usd": 0.0123456}},
        {"usage": {"cost_usd": 0.5}, "cached": True},  # replayed from the cache: free
        {"usage": {"cost_usd": 0.25}, "cached": False},
        {"usage": None},
        {"usage": {"cost_usd": None}},
        {},
    ])  # fmt: skip
    assert run_cost_usd(tmp_path) == 0.262346
    (tmp_path / "llm" / "calls.jsonl").unlink()
    (tmp_path / "llm" / "calls.jsonl").mkdir()  # unreadable: costs nothing we can tell
    assert run_cost_usd(tmp_path) == 0.0


def test_the_peak_memory_is_this_processs_in_mebibytes_to_a_tenth():
    before = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    peak = peak_rss_mb()
    after = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss
    assert round(before / 1024.0, 1) <= peak <= round(after / 1024.0, 1)
    assert type(peak) is float and peak == round(peak, 1) and peak > 10.0


def test_a_complete_task_is_left_alone_and_reports_its_recorded_cost(tmp_path: Path):
    task = Task("idfra", "giraffe", "giraffe", 0, 1)
    folder = idfra_run(task.run_dir(tmp_path), "giraffe", "giraffe", [(0, True, True)])
    transcript(folder, [{"usage": {"cost_usd": 0.125}}, {"usage": {"cost_usd": 1}, "cached": True}])
    before = stamps(folder)
    started = time.perf_counter()
    outcome = execute_task(task, OFFLINE, tmp_path, None)
    took = time.perf_counter() - started
    assert (outcome.status, outcome.error, outcome.cost_usd) == ("completed", None, 0.125)
    assert (outcome.host, outcome.pid, outcome.node_id) == (socket.gethostname(), os.getpid(), None)
    # the attempt's own wall time, in seconds to the millisecond
    assert type(outcome.seconds) is float and 0.0 <= outcome.seconds <= round(took, 3) + 0.001
    assert outcome.seconds == round(outcome.seconds, 3)
    assert outcome.max_rss_mb is not None and outcome.max_rss_mb > 10.0
    assert stamps(folder) == before


def test_an_expected_error_is_one_line_and_an_unexpected_one_ends_with_where_it_was_raised(
    tmp_path: Path,
):
    missing = tmp_path / "no-such-set.json"
    for method in ("idfra", "bloxnet"):
        lost = execute_task(Task(method, "tower", str(missing), 0, 1), OFFLINE, tmp_path, None)  # type: ignore[arg-type]
        assert lost.status == "failed" and lost.cost_usd == 0.0
        assert lost.error is not None and lost.error.startswith(
            f"BlockSetError: {missing}: no such block set file"
        )
        assert " | " not in lost.error
    # an IDfRA run of no iterations: a ValueError, not one of ours, after its config is saved
    task = Task("idfra", "tower", "giraffe", 0, 17)
    odd = execute_task(task, OFFLINE, tmp_path, None)
    message = "ValueError: nothing to select from: the run has no iterations"
    assert odd.status == "failed" and odd.error is not None
    assert re.fullmatch(rf"{message} \| at selector\.py:\d+ in select", odd.error), odd.error
    config = json.loads((task.run_dir(tmp_path) / "config.json").read_text())
    assert {k: config[k] for k in ("target", "blockset", "iterations", "agent", "seed")} == {
        "target": "tower",
        "blockset": "giraffe",
        "iterations": 0,
        "agent": "offline",
        "seed": 17,
    }
    assert (config["model"], config["base_url"], config["gif"]) == (None, None, False)


def test_a_run_that_ends_without_a_final_plan_is_a_failed_task(tmp_path: Path):
    task = Task("bloxnet", "tower", "giraffe", 0, 1)  # no candidates: nothing to select
    outcome = execute_task(task, OFFLINE, tmp_path, None)
    assert (outcome.status, outcome.error) == ("failed", "the run left no final plan")
    assert (task.run_dir(tmp_path) / "bloxnet.json").is_file()


def test_a_partial_idfra_run_goes_on_with_its_own_config_and_the_new_iteration_count(
    tmp_path: Path, monkeypatch
):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    task = Task("idfra", "tower", "giraffe", 0, 17)
    slots = CountingSlots()
    with FakeOpenAIServer(default=Status(400, "not served here")) as server:
        first = TaskSettings("llm", "model-a", server.url, 3, False, 1, 0)
        failed = execute_task(task, first, tmp_path, slots)  # type: ignore[arg-type]
        assert failed.status == "failed" and failed.error is not None
        assert failed.error.startswith("LLMError: ") and " | " not in failed.error
        assert f"HTTP 400 from {server.url}/chat/completions: not served here" in failed.error
        assert slots.held == len(server.requests) == 1
        path = task.run_dir(tmp_path) / "config.json"
        config = json.loads(path.read_text())
        assert (config["model"], config["base_url"], config["iterations"]) == (
            "model-a",
            server.url,
            3,
        )
        # the next attempt keeps the run's model and seed, and takes the new iteration count
        again = TaskSettings("llm", "model-b", server.url, 5, True, 1, 0)
        assert execute_task(task, again, tmp_path, None).status == "failed"
        config = json.loads(path.read_text())
        assert (config["model"], config["seed"], config["iterations"], config["gif"]) == (
            "model-a",
            17,
            5,
            False,
        )
        assert [r["model"] for r in server.requests] == ["model-a", "model-a"]


def test_an_llm_blox_net_task_asks_for_its_candidates_at_once_through_the_request_slots(
    tmp_path: Path, monkeypatch
):
    monkeypatch.setenv("OPENAI_API_KEY", "sk-test")
    task = Task("bloxnet", "tower", "giraffe", 0, 17)
    slots = CountingSlots()
    # each answer takes 0.5 s: the two candidates' first requests overlap when asked at once
    with FakeOpenAIServer(default=Status(400, "not served here", delay_s=0.5)) as server:
        settings = TaskSettings("llm", "model-a", server.url, 1, False, 2, 0)
        outcome = execute_task(task, settings, tmp_path, slots)  # type: ignore[arg-type]
        assert outcome.status == "failed" and outcome.error is not None
        assert outcome.error.startswith("LLMError: design.description: HTTP 400")
        assert len(server.requests) == slots.held == 2 and server.max_in_flight == 2
        assert [r["model"] for r in server.requests] == ["model-a", "model-a"]
    asked = read_transcript(task.run_dir(tmp_path))
    assert sorted(e["sample_key"] for e in asked) == [
        "design-0/candidate-0",
        "design-0/candidate-1",
    ]


def test_an_llm_task_without_a_model_server_names_the_setting_it_needs(tmp_path: Path, monkeypatch):
    for name in ("OPENAI_API_KEY", "OPENAI_BASE_URL"):
        monkeypatch.delenv(name, raising=False)
    task = Task("bloxnet", "tower", "giraffe", 0, 17)
    settings = TaskSettings("llm", "model-a", None, 1, False, 1, 0)
    outcome = execute_task(task, settings, tmp_path, None)
    assert outcome.status == "failed" and outcome.error is not None
    assert outcome.error.startswith('ConfigError: agent = "llm" needs a model server: ')
