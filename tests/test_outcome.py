"""The build models: typed keyframes, and the execution record as it is stored."""

from __future__ import annotations

import json
from pathlib import Path

import pytest
from pydantic import ValidationError

from idfra.outcome import BlockOutcome, Event, ExecutionResult, Keyframe


def _block(index: int, *, missing: bool = False) -> BlockOutcome:
    return BlockOutcome(
        index=index,
        name=f"b{index}",
        instance=None if missing else f"cube_{index}",
        planned_mm=(0.0, 0.0, 12.5),
        final_mm=None if missing else (0.0, 0.0, 12.5),
        error_mm=None if missing else 0.1,
        orientation_error_rad=None if missing else 0.0,
        ok=not missing,
        missing=missing,
    )


def _result() -> ExecutionResult:
    # block 1 is missing: keyframes after blocks 0 and 2, then the final frame
    return ExecutionResult(
        success=False,
        blocks_correct=2,
        blocks_total=3,
        missing_blocks=["cube_9"],
        blocks=[_block(0), _block(1, missing=True), _block(2)],
        events=[Event(type="knocked_over", block=0, sim_time=1.5, detail="moved 4 mm")],
        sim_seconds=3.0,
        wall_seconds=1.0,
        keyframes=[
            Keyframe(path=Path("keyframes/00_block00.png"), kind="placement", block_index=0),
            Keyframe(path=Path("keyframes/01_block02.png"), kind="placement", block_index=2),
            Keyframe(path=Path("keyframes/02_final.png"), kind="final"),
        ],
        gif=None,
        views={"front": "final_front.png"},
    )


def test_stored_keyframes_are_paths_and_read_back_typed():
    stored = json.loads(json.dumps(_result().to_json()))
    assert stored["keyframes"] == [
        "keyframes/00_block00.png",
        "keyframes/01_block02.png",
        "keyframes/02_final.png",
    ]
    again = ExecutionResult.model_validate(stored)
    assert again == _result()
    assert [(k.kind, k.block_index) for k in again.keyframes] == [
        ("placement", 0),
        ("placement", 2),
        ("final", None),
    ]


def test_keyframes_do_not_depend_on_file_names():
    stored = _result().to_json()
    stored["keyframes"] = ["a.png", "b.png", "c.png"]
    again = ExecutionResult.model_validate(stored)
    assert [k.block_index for k in again.keyframes] == [0, 2, None]


def test_all_keyframes_end_with_the_final_views():
    frames = _result().all_keyframes()
    assert [k.kind for k in frames] == ["placement", "placement", "final", "view"]
    assert frames[-1].path == Path("final_front.png")


def test_a_stored_record_with_too_few_keyframes_is_rejected():
    stored = _result().to_json()
    stored["keyframes"] = stored["keyframes"][1:]
    with pytest.raises(ValidationError, match="one per block the robot tried"):
        ExecutionResult.model_validate(stored)


def test_a_placement_keyframe_names_its_block():
    with pytest.raises(ValidationError, match="block_index"):
        Keyframe(path=Path("k.png"), kind="placement")
    with pytest.raises(ValidationError, match="block_index"):
        Keyframe(path=Path("k.png"), kind="final", block_index=3)


def test_a_block_that_was_never_built_is_not_built():
    assert _block(0).built and not _block(1, missing=True).built
