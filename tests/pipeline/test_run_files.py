"""The run directory's files: run.json and execution.json written from models, read back."""

from __future__ import annotations

import json
from pathlib import Path

import pytest

from idfra.agents.base import Feedback, IterationRecord, Selection
from idfra.check import CheckReport
from idfra.errors import InputError
from idfra.outcome import BlockOutcome, Event, ExecutionResult, Keyframe
from idfra.pipeline import RunConfig, RunStore, load_build
from idfra.pipeline.run_files import (
    EXECUTION_FILE,
    UsageTotals,
    build_summary,
    relative_path,
    save_execution,
)
from idfra.plan import parse_plan

CUBE = {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25}, "position": {"x": 0, "y": 0}}
REPORT = CheckReport(
    ok=True,
    schema_ok=True,
    stable=True,
    stable_in_order=True,
    max_displacement_mm=0.0,
    missing_blocks=[],
    blocks=[],
)


def _execution(folder: Path) -> ExecutionResult:
    block = BlockOutcome(
        index=0,
        name="cube",
        instance="cube_1",
        planned_mm=(0.0, 0.0, 12.5),
        final_mm=(0.0, 0.0, 12.4),
        error_mm=0.1,
        orientation_error_rad=0.0,
        ok=True,
        placed=True,
    )
    return ExecutionResult(
        success=True,
        blocks_correct=1,
        blocks_total=1,
        missing_blocks=[],
        blocks=[block],
        events=[Event(type="pick_failed", block=0, sim_time=0.5, detail="no contact")],
        sim_seconds=2.0,
        wall_seconds=1.0,
        keyframes=[
            Keyframe(path=folder / "keyframes/00_block00.png", kind="placement", block_index=0),
            Keyframe(path=folder / "keyframes/01_final.png", kind="final"),
        ],
        gif=str(folder / "execution.gif"),
        views={"front": str(folder / "final_front.png")},
    )


def test_execution_json_stores_paths_relative_to_its_folder(tmp_path: Path):
    save_execution(_execution(tmp_path), tmp_path)
    stored = json.loads((tmp_path / EXECUTION_FILE).read_text())
    assert stored["keyframes"] == ["keyframes/00_block00.png", "keyframes/01_final.png"]
    assert stored["views"] == {"front": "final_front.png"}
    assert stored["gif"] == "execution.gif"


def test_a_stored_build_reads_back_with_typed_events_and_keyframes(tmp_path: Path):
    moved = tmp_path / "elsewhere"
    save_execution(_execution(tmp_path), tmp_path)
    moved.mkdir()
    (moved / EXECUTION_FILE).write_bytes((tmp_path / EXECUTION_FILE).read_bytes())
    build = load_build(moved)
    assert build is not None
    assert build.events == [Event(type="pick_failed", block=0, sim_time=0.5, detail="no contact")]
    assert [(k.kind, k.block_index, k.path) for k in build.keyframes] == [
        ("placement", 0, moved / "keyframes/00_block00.png"),
        ("final", None, moved / "keyframes/01_final.png"),
        ("view", None, moved / "final_front.png"),
    ]
    assert build.gif == moved / "execution.gif"


def test_the_agents_see_only_blocks_that_were_built(tmp_path: Path):
    result = _execution(tmp_path)
    never = result.blocks[0].model_copy(
        update={"index": 1, "final_mm": None, "error_mm": None, "orientation_error_rad": None}
    )
    result = result.model_copy(update={"blocks": [result.blocks[0], never], "keyframes": []})
    assert [b.index for b in build_summary(result, tmp_path).blocks] == [0]


def test_a_damaged_execution_json_is_bad_input(tmp_path: Path):
    (tmp_path / EXECUTION_FILE).write_text('{"success": true}')
    with pytest.raises(InputError, match="not an execution record"):
        load_build(tmp_path)


def test_run_json_has_the_documented_shape_and_reads_back(tmp_path: Path):
    store = RunStore(tmp_path)
    config = RunConfig(target="cube", blockset="house", seed=4)
    plan = parse_plan([CUBE], source="test")
    folder = store.iteration_dir(0)
    save_execution(_execution(folder), folder)
    record = IterationRecord(
        index=0,
        plan=plan,
        check=REPORT,
        build=load_build(folder),
        feedback=Feedback(resemblance="a cube"),
    )
    store.save_iteration(record)
    usage = UsageTotals(calls=2, input_tokens=10, output_tokens=5, cost_usd=0.25)
    content = store.write_summary(config, [record], Selection(0, "only one"), usage)
    on_disk = json.loads((tmp_path / "run.json").read_text())
    assert on_disk == content
    assert list(on_disk) == [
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
    ]
    assert on_disk["stop"] is None  # the loop says why it stopped; this summary is by hand
    assert on_disk["iterations"] == [
        {
            "index": 0,
            "plan": "iterations/00/plan.json",
            "missing_blocks": [],
            "stable": True,
            "execution": {"success": True, "blocks_correct": 1, "blocks_total": 1},
            "feedback": "iterations/00/feedback.json",
        }
    ]
    assert on_disk["usage"] == {
        "calls": 2,
        "input_tokens": 10,
        "output_tokens": 5,
        "cost_usd": 0.25,
    }
    summary = store.load_summary()
    assert summary.selected_iteration == 0 and summary.final_plan == "final_plan.json"
    assert summary.iterations[0].execution is not None
    assert summary.model_dump(mode="json") == on_disk


def test_a_run_json_of_another_shape_is_bad_input(tmp_path: Path):
    (tmp_path / "run.json").write_text('{"target": "cube"}')
    with pytest.raises(InputError, match="not a run summary"):
        RunStore(tmp_path).load_summary()


def test_paths_outside_the_folder_stay_as_given(tmp_path: Path):
    assert relative_path(tmp_path / "a" / "b.png", tmp_path) == str(Path("a/b.png"))
    assert relative_path("/elsewhere/c.png", tmp_path) == "/elsewhere/c.png"
