"""The four roles of the IDfRA loop (paper §III) and what they exchange.

The LLM-driven agents and the offline (rule-based) agents implement the same protocols,
so the pipeline never knows which it is talking to.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Protocol

from pydantic import BaseModel, ConfigDict, Field

from idfra.blocks import BlockSet
from idfra.check import CheckReport
from idfra.plan import AssemblyPlan


class Feedback(BaseModel):
    """The Judge's answer (paper §III-B); extra keys a model adds are kept."""

    model_config = ConfigDict(extra="allow")

    unavailable_blocks: str = ""
    missing_block_impact: str = ""
    resemblance: str = ""
    suggestions: list[str] = Field(default_factory=list)


class BlockOutcome(BaseModel):
    """How one plan block came out of the robot build."""

    index: int
    name: str
    instance: str | None
    planned_mm: tuple[float, float, float]
    final_mm: tuple[float, float, float]
    error_mm: float
    orientation_error_rad: float
    ok: bool


class BuildSummary(BaseModel):
    """What the robot build did, as the agents need it (a view of the executor's result)."""

    success: bool
    blocks_correct: int
    blocks_total: int
    missing_blocks: list[str] = Field(default_factory=list)
    blocks: list[BlockOutcome] = Field(default_factory=list)
    events: list[dict] = Field(default_factory=list)
    keyframes: list[Path] = Field(default_factory=list)  # absolute paths, build order, then finals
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
    extras: dict = field(default_factory=dict)


@dataclass(frozen=True)
class Context:
    """What every agent call knows: the target and the blocks it may use."""

    target: str
    blockset: BlockSet
    work_dir: Path | None = None  # where an agent may write images it needs (renders)


@dataclass(frozen=True)
class Selection:
    """The Selector's choice and how it got there."""

    iteration: int
    reason: str
    bracket: list[dict] = field(default_factory=list)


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
