"""A Blox-Net run directory read back as models: ``bloxnet.json`` and each candidate's files.

`BloxNetStore` is the one reader of these files (the report and the evaluation); like
`RunStore` it reads confined to the directory, and a damaged or wrong-typed file is one
`InputError` naming it.
"""

from __future__ import annotations

from dataclasses import dataclass

from pydantic import Field

from idfra.check import CheckReport
from idfra.confined import ConfinedStore, LenientModel
from idfra.jsonfile import read_json_file
from idfra.plan import AssemblyPlan, parse_plan

SUMMARY_FILE = "bloxnet.json"
CANDIDATES_DIR = "candidates"
RENDER_FILE = "render.png"


class Instability(LenientModel):
    """The first block to fall in a candidate's check."""

    name: str
    displacement_mm: float


class Correction(LenientModel):
    """One correction round of a candidate."""

    round: int
    instability: Instability
    stable_after: bool | None = None
    note: str | None = None
    error: str | None = None
    plan: str | None = None


class CandidateEntry(LenientModel):
    """One candidate as ``bloxnet.json`` lists it (paths relative to the run directory)."""

    index: int
    plan: str | None = None
    stable: bool = False
    corrections: list[Correction] = Field(default_factory=list)
    rating: int | None = None
    guesses: list[str] | None = None
    rating_error: str | None = None
    missing_blocks: list[str] | None = None
    first_unstable: Instability | None = None
    blocks: int = 0
    error: str | None = None


class Usage(LenientModel):
    calls: int = 0
    cost_usd: float = 0.0


class BloxNetSummary(LenientModel):
    """``bloxnet.json``."""

    target: str
    blockset: str
    agent: str
    model: str | None = None
    seed: int | None = None
    corrections_allowed: int | None = None
    candidates: list[CandidateEntry]
    selected_candidate: int | None = None
    selection_reason: str | None = None
    final_plan: str | None = None
    good: bool | None = None
    usage: Usage | None = None


class Rating(LenientModel):
    """``candidates/NN/rating.json``."""

    rated: bool = False
    note: str | None = None
    reason: str | None = None
    error: str | None = None


@dataclass
class StoredCandidate:
    entry: CandidateEntry
    folder: str  # e.g. "candidates/02"
    plan: AssemblyPlan | None
    check: CheckReport | None
    rating: Rating | None

    def file(self, name: str) -> str:
        return f"{self.folder}/{name}"


def candidate_folder(index: int) -> str:
    return f"{CANDIDATES_DIR}/{index:02d}"


class BloxNetStore(ConfinedStore):
    """A Blox-Net run directory, read confined to it."""

    def is_bloxnet_dir(self) -> bool:
        return self.files.find(SUMMARY_FILE) is not None

    def read_summary(self) -> BloxNetSummary | None:
        summary: BloxNetSummary | None = self.files.model(
            BloxNetSummary, SUMMARY_FILE, "a Blox-Net summary"
        )
        return summary

    def load_summary(self) -> BloxNetSummary:
        return self.required(
            self.read_summary(), f"{self.root}: not a Blox-Net run directory (no {SUMMARY_FILE})"
        )

    def plan(self, relative: str | None) -> AssemblyPlan | None:
        """A plan file of the run, or None when absent (or outside the directory)."""
        path = self.files.find(relative)
        return None if path is None else parse_plan(read_json_file(path), source=str(path))

    def read_candidate(self, entry: CandidateEntry) -> StoredCandidate:
        folder = candidate_folder(entry.index)
        return StoredCandidate(
            entry=entry,
            folder=folder,
            plan=self.plan(entry.plan),
            check=self.files.model(CheckReport, f"{folder}/check.json", "a check report"),
            rating=self.files.model(Rating, f"{folder}/rating.json", "a rating record"),
        )
