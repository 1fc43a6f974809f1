"""What a robot build produced: events, one outcome per plan block, the whole result.

These models are the one vocabulary of a build: the simulator returns them, the run
directory stores them (``execution.json``) and the agents read them back. They import
nothing of the simulator, so the agents can use them without PyBullet.
"""

from __future__ import annotations

from typing import Any

from pydantic import BaseModel


class Event(BaseModel):
    """Something that went wrong (or notably right) during the build."""

    type: str  # pick_failed, ik_failed, timeout, knocked_over, reorientation_failed, ...
    block: int | None = None  # plan index
    sim_time: float = 0.0
    detail: str = ""


class BlockOutcome(BaseModel):
    index: int
    name: str
    instance: str | None
    planned_mm: list[float]
    final_mm: list[float] | None
    error_mm: float | None
    orientation_error_rad: float | None
    ok: bool
    missing: bool = False
    placed: bool = False  # the robot released it at its planned pose
    moved: bool = False  # it left the pose it settled in after its placement
    fell: bool = False  # it ended turned away from its planned orientation (toppled)


class ExecutionResult(BaseModel):
    """The outcome of one build (the ``execute`` JSON plus facts for the Judge)."""

    success: bool
    blocks_correct: int
    blocks_total: int
    missing_blocks: list[str]
    blocks: list[BlockOutcome]
    events: list[Event]
    sim_seconds: float
    wall_seconds: float
    keyframes: list[str]
    gif: str | None
    views: dict[str, str] = {}
    render_seconds: float = 0.0
    seed: int = 0
    spawn_sampled: bool = True  # False: the deterministic fallback layout was used

    def to_json(self) -> dict[str, Any]:
        return self.model_dump(mode="json")
