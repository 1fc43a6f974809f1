"""The report of one Blox-Net run directory: header, one card per candidate, selection."""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from idfra.baseline.run_files import BloxNetStore, Correction, Instability
from idfra.report.files import ImageSources
from idfra.report.run import Header, money
from idfra.report.scene import scene_blocks


@dataclass
class CandidateCard:
    index: int
    render: str | None
    stable: bool
    missing_blocks: list[str]
    blocks: int
    corrections: list[Correction]
    rating: int | None
    guesses: list[str] | None
    rating_note: str | None
    error: str | None
    first_unstable: Instability | None


@dataclass
class BloxNetPage:
    kind: str
    header: Header
    candidates: list[CandidateCard]
    selected: int | None
    selection_reason: str | None
    scenes: list[dict[str, Any]] = field(default_factory=list)
    default_scene: int = 0


def bloxnet_page(store: BloxNetStore, images: ImageSources) -> BloxNetPage:
    summary = store.load_summary()
    cards: list[CandidateCard] = []
    scenes: list[dict[str, Any]] = []
    selected = summary.selected_candidate
    for entry in summary.candidates:
        stored = store.read_candidate(entry)
        rating = stored.rating
        cards.append(
            CandidateCard(
                index=entry.index,
                render=images.src(stored.file("render.png")),
                stable=entry.stable,
                missing_blocks=list(entry.missing_blocks or []),
                blocks=entry.blocks,
                corrections=list(entry.corrections),
                rating=entry.rating,
                guesses=entry.guesses,
                rating_note=entry.rating_error
                or (rating.note or rating.reason if rating else None),
                error=entry.error,
                first_unstable=entry.first_unstable,
            )
        )
        if stored.plan is not None:
            scenes.append(
                {
                    "label": f"candidate {entry.index}",
                    "blocks": scene_blocks(stored.plan, stored.check),
                    "candidate": entry.index,
                }
            )
    usage = summary.usage
    header = Header(
        title=f"Blox-Net run: {summary.target}",
        fields=[
            ("Target", summary.target),
            ("Block set", summary.blockset),
            ("Agent", summary.agent),
            ("Model", summary.model or "none (offline)"),
            ("Seed", "?" if summary.seed is None else str(summary.seed)),
            ("Candidates", str(len(cards))),
            (
                "Corrections allowed",
                "?" if summary.corrections_allowed is None else str(summary.corrections_allowed),
            ),
            ("Model calls", str(usage.calls if usage else 0)),
            ("Cost", money(usage.cost_usd if usage else None)),
        ],
    )
    default_scene = next(
        (i for i, s in enumerate(scenes) if s["candidate"] == selected), max(len(scenes) - 1, 0)
    )
    return BloxNetPage(
        kind="bloxnet",
        header=header,
        candidates=cards,
        selected=selected,
        selection_reason=summary.selection_reason,
        scenes=scenes,
        default_scene=default_scene,
    )
