"""The four roles of the IDfRA loop (paper §III) and what they exchange.

The LLM-driven agents and the offline (rule-based) agents implement the same protocols,
so the pipeline never knows which it is talking to. A build reaches them in the build
models of ``idfra.outcome`` (``BlockOutcome``, ``Event``, ``Keyframe``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Protocol

from pydantic import BaseModel, ConfigDict, Field

from idfra.blocks import BlockSet
from idfra.check import CheckReport
from idfra.config import DEFAULT_PLACEMENT_ERROR_MM
from idfra.outcome import BlockOutcome, Event, Keyframe
from idfra.plan import AssemblyPlan

__all__ = [
    "Agents",
    "BlockOutcome",
    "BuildSummary",
    "Context",
    "Designer",
    "Event",
    "Feedback",
    "IterationRecord",
    "Judge",
    "Keyframe",
    "Replanner",
    "Selection",
    "Selector",
]


class Feedback(BaseModel):
    """The Judge's answer (paper §III-B); extra keys a model adds are kept."""

    model_config = ConfigDict(extra="allow")

    unavailable_blocks: str = ""
    missing_block_impact: str = ""
    resemblance: str = ""
    suggestions: list[str] = Field(default_factory=list)


class BuildSummary(BaseModel):
    """What the robot build did, as the agents need it (a view of the executor's result).

    ``blocks`` holds the blocks that stood on the table at the end (missing blocks are
    left out); ``keyframes`` are absolute paths: placements in build order, the final
    frame, then the final views.
    """

    success: bool
    blocks_correct: int
    blocks_total: int
    missing_blocks: list[str] = Field(default_factory=list)
    blocks: list[BlockOutcome] = Field(default_factory=list)
    events: list[Event] = Field(default_factory=list)
    keyframes: list[Keyframe] = Field(default_factory=list)
    gif: Path | None = None


@dataclass
class IterationRecord:
    """One completed iteration: the plan, the physics check, the build and the feedback."""

    index: int
    plan: AssemblyPlan
    check: CheckReport
    build: BuildSummary | None
    feedback: Feedback | None = None
    failed: str | None = None  # why an agent could not produce this iteration's next step
    render: Path | None = None
    extras: dict[str, Any] = field(default_factory=dict)


@dataclass(frozen=True)
class Context:
    """What every agent call knows: the target and the blocks it may use."""

    target: str
    blockset: BlockSet
    work_dir: Path | None = None  # where an agent may write images it needs (renders)
    # how far the robot may misplace a block (mm): smaller placement margins are fragile
    placement_error_mm: float = DEFAULT_PLACEMENT_ERROR_MM


@dataclass(frozen=True)
class Selection:
    """The Selector's choice and how it got there."""

    iteration: int
    reason: str
    bracket: list[dict[str, Any]] = field(default_factory=list)


class Designer(Protocol):
    def design(self, ctx: Context) -> AssemblyPlan:
        """The initial plan (iteration 0)."""
        ...


class Judge(Protocol):
    def judge(self, ctx: Context, record: IterationRecord) -> Feedback:
        """Feedback on one iteration's build."""
        ...


class Replanner(Protocol):
    def replan(self, ctx: Context, history: list[IterationRecord]) -> AssemblyPlan:
        """The next plan, from every previous iteration (the last one carries the feedback)."""
        ...


class Selector(Protocol):
    def select(self, ctx: Context, history: list[IterationRecord]) -> Selection:
        """The final design among all iterations."""
        ...


@dataclass(frozen=True)
class Agents:
    designer: Designer
    judge: Judge
    replanner: Replanner
    selector: Selector
    kind: str  # "llm" or "offline"
    usage: object | None = None  # LLM agents: a callable returning the client's Usage snapshot
