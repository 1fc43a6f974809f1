"""What a robot build produced: events, one outcome per plan block, keyframes, the result.

These models are the one vocabulary of a build: the simulator returns them, the run
directory stores them (``execution.json``) and the agents read them back. They import
nothing of the simulator, so the agents can use them without PyBullet.
"""

from __future__ import annotations

from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, field_serializer, model_validator

KeyframeKind = Literal["placement", "final", "view"]


class Event(BaseModel):
    """Something that went wrong (or notably right) during the build."""

    type: str  # pick_failed, ik_failed, timeout, knocked_over, reorientation_failed, ...
    block: int | None = None  # plan index
    sim_time: float = 0.0
    detail: str = ""


class Keyframe(BaseModel):
    """One image of a build.

    ``placement``: after the robot tried to place plan block ``block_index``; ``final``:
    the diagonal camera after the build; ``view``: another final view (front, side).
    """

    path: Path
    kind: KeyframeKind
    block_index: int | None = None

    @model_validator(mode="after")
    def _placements_name_their_block(self) -> Keyframe:
        if (self.kind == "placement") != (self.block_index is not None):
            raise ValueError(
                f"keyframe {self.path}: a placement keyframe needs a block_index and only it "
                f"(got kind {self.kind!r}, block_index {self.block_index!r})"
            )
        return self


class BlockOutcome(BaseModel):
    """How one plan block came out of the build (None: it was never built)."""

    index: int
    name: str
    instance: str | None
    planned_mm: tuple[float, float, float]
    final_mm: tuple[float, float, float] | None
    error_mm: float | None
    orientation_error_rad: float | None
    ok: bool
    missing: bool = False
    placed: bool = False  # the robot released it at its planned pose
    moved: bool = False  # it left the pose it settled in after its placement
    fell: bool = False  # it ended turned away from its planned orientation (toppled)

    @property
    def built(self) -> bool:
        """The block stood on the table at the end (it had a body and was measured)."""
        return self.error_mm is not None


class ExecutionResult(BaseModel):
    """The outcome of one build (the ``execute`` JSON plus facts for the Judge).

    On disk ``keyframes`` is a list of paths (the ``execute`` JSON): one after each block
    the robot tried, in plan order, then the final frame; ``views`` holds the final views
    by camera. Reading the file back types them again from that order.
    """

    success: bool
    blocks_correct: int
    blocks_total: int
    missing_blocks: list[str]
    blocks: list[BlockOutcome]
    events: list[Event]
    sim_seconds: float
    wall_seconds: float
    keyframes: list[Keyframe]
    gif: str | None
    views: dict[str, str] = {}
    render_seconds: float = 0.0
    seed: int = 0
    spawn_sampled: bool = True  # False: the deterministic fallback layout was used

    @field_serializer("keyframes")
    def _keyframe_paths(self, keyframes: list[Keyframe]) -> list[str]:
        return [str(k.path) for k in keyframes]

    @model_validator(mode="before")
    @classmethod
    def _typed_keyframes(cls, data: Any) -> Any:
        if not isinstance(data, dict):
            return data
        frames = data.get("keyframes")
        if not isinstance(frames, list) or not all(isinstance(f, (str, Path)) for f in frames):
            return data
        if not frames:
            return data
        tried = [
            b.index if isinstance(b, BlockOutcome) else b.get("index")
            for b in data.get("blocks", [])
            if not (b.missing if isinstance(b, BlockOutcome) else b.get("missing", False))
        ]
        if len(frames) != len(tried) + 1:
            raise ValueError(
                f"keyframes: expected one per block the robot tried ({len(tried)}) and the "
                f"final frame, got {len(frames)}"
            )
        typed = [
            Keyframe(path=Path(p), kind="placement", block_index=i)
            for p, i in zip(frames[:-1], tried, strict=True)
        ]
        typed.append(Keyframe(path=Path(frames[-1]), kind="final"))
        return {**data, "keyframes": typed}

    def all_keyframes(self) -> list[Keyframe]:
        """Placement keyframes in build order, the final frame, then the final views."""
        views = [Keyframe(path=Path(p), kind="view") for p in self.views.values()]
        return [*self.keyframes, *views]

    def to_json(self) -> dict[str, Any]:
        return self.model_dump(mode="json")
