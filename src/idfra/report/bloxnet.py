"""The report of one Blox-Net run directory: header, one card per candidate, selection."""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from idfra.check import CheckReport
from idfra.errors import InputError
from idfra.report.files import ImageSources, inside, read_json, read_json_if
from idfra.report.run import Header, load_plan_file, money
from idfra.report.scene import scene_blocks

SUMMARY_FILE = "bloxnet.json"


@dataclass
class CandidateCard:
    index: int
    render: str | None
    stable: bool
    missing_blocks: list[str]
    blocks: int
    corrections: list[dict[str, Any]]
    rating: int | None
    guesses: list[str] | None
    rating_note: str | None
    error: str | None
    first_unstable: dict[str, Any] | None


@dataclass
class BloxNetPage:
    kind: str
    header: Header
    candidates: list[CandidateCard]
    selected: int | None
    selection_reason: str | None
    scenes: list[dict[str, Any]] = field(default_factory=list)
    default_scene: int = 0


def is_bloxnet_dir(path: Path) -> bool:
    return (path / SUMMARY_FILE).is_file()


def bloxnet_page(root: Path, images: ImageSources) -> BloxNetPage:
    summary = read_json(root / SUMMARY_FILE)
    if not isinstance(summary, dict) or not isinstance(summary.get("candidates"), list):
        raise InputError(f"{root / SUMMARY_FILE}: no candidates list")
    cards: list[CandidateCard] = []
    scenes: list[dict[str, Any]] = []
    selected = summary.get("selected_candidate")
    for entry in summary["candidates"]:
        index = int(entry.get("index", len(cards)))
        folder = root / "candidates" / f"{index:02d}"
        rating = read_json_if(folder / "rating.json") or {}
        cards.append(
            CandidateCard(
                index=index,
                render=images.src(folder / "render.png"),
                stable=bool(entry.get("stable")),
                missing_blocks=list(entry.get("missing_blocks") or []),
                blocks=int(entry.get("blocks") or 0),
                corrections=list(entry.get("corrections") or []),
                rating=entry.get("rating"),
                guesses=entry.get("guesses"),
                rating_note=entry.get("rating_error") or rating.get("note") or rating.get("reason"),
                error=entry.get("error"),
                first_unstable=entry.get("first_unstable"),
            )
        )
        plan_path = inside(root, entry.get("plan"))
        if plan_path is not None:
            check_path = folder / "check.json"
            check = (
                CheckReport.model_validate(read_json(check_path)) if check_path.is_file() else None
            )
            scenes.append(
                {
                    "label": f"candidate {index}",
                    "blocks": scene_blocks(load_plan_file(plan_path), check),
                    "candidate": index,
                }
            )
    usage = summary.get("usage") or {}
    header = Header(
        title=f"Blox-Net run: {summary.get('target', '?')}",
        fields=[
            ("Target", str(summary.get("target", "?"))),
            ("Block set", str(summary.get("blockset", "?"))),
            ("Agent", str(summary.get("agent", "?"))),
            ("Model", str(summary.get("model") or "none (offline)")),
            ("Seed", str(summary.get("seed", "?"))),
            ("Candidates", str(len(cards))),
            ("Corrections allowed", str(summary.get("corrections_allowed", "?"))),
            ("Model calls", str(usage.get("calls", 0))),
            ("Cost", money(usage.get("cost_usd"))),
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
        selection_reason=summary.get("selection_reason"),
        scenes=scenes,
        default_scene=default_scene,
    )
