"""One numbering of iterations: the terminal, the folders, run.json and the report all say
``iteration N`` for the folder ``iterations/NN`` (0 is the initial design)."""

from __future__ import annotations

import dataclasses
from pathlib import Path

from idfra.agents.offline import OfflineReplanner, offline_agents
from idfra.pipeline import Loop, Progress, RunConfig, RunStore
from idfra.pipeline.loop import iteration_label
from idfra.report import write_report
from tests.pipeline.test_offline_search import PerfectRobot, _plan_file


def test_the_label_is_the_index_with_how_far_the_run_is():
    assert iteration_label(0, 10) == "iteration 0 (1 of 10)"
    assert iteration_label(4, 10) == "iteration 4 (5 of 10)"


def test_terminal_folders_run_json_and_report_number_iterations_alike(tmp_path: Path):
    said: list[str] = []
    agents = dataclasses.replace(offline_agents(), replanner=OfflineReplanner())
    config = RunConfig(target="giraffe", blockset="giraffe", iterations=2, gif=False,
                       initial_plan=_plan_file(tmp_path), patience=0)  # fmt: skip
    store = RunStore(tmp_path / "run")
    summary = Loop(config, agents, PerfectRobot(), store, Progress(say=said.append)).run()
    planning = [line for line in said if line.endswith(": planning")]
    assert planning == ["iteration 0 (1 of 2): planning", "iteration 1 (2 of 2): planning"]
    assert [it["index"] for it in summary["iterations"]] == [0, 1]
    assert [it["plan"] for it in summary["iterations"]] == [
        "iterations/00/plan.json",
        "iterations/01/plan.json",
    ]
    selected = summary["selected_iteration"]
    html = write_report(store.root).path.read_text()
    assert f'Selected: <a href="#iteration-{selected}">iteration {selected}</a>.' in html
    assert [f"iteration {i}" for i in (0, 1)] == [line.split(" (")[0] for line in planning]
