"""The Replanner's record of every design tried so far (paper §III-B), as readable JSON.

One entry per iteration: its index, its blocks compactly (one line each, build order), what
happened (missing blocks tied to their plan steps, stable under gravity, the robot's build)
and the Judge's feedback. The original passed a Python repr of the plain-text plans inside a
JSON string; this is structured, and carries the outcomes the plans had.
"""

from __future__ import annotations

import json
from typing import Any

from idfra.agents.base import IterationRecord
from idfra.blocks import BlockSet
from idfra.inventory import allocate
from idfra.plan import AssemblyPlan, PlacedBlock

DECIMALS_MM = 1
DECIMALS_COLOR = 2


def number(value: float, decimals: int = DECIMALS_MM) -> float | int:
    """A value rounded for a prompt: integers without a decimal point."""
    rounded = round(float(value), decimals)
    return int(rounded) if rounded == int(rounded) else rounded


def compact_block(step: int, block: PlacedBlock, *, semantics: bool = True) -> dict[str, Any]:
    """One block as a flat mapping: step, (name), shape, dimensions, position, yaw, (color)."""
    item = block.to_json()
    out: dict[str, Any] = {"step": step}
    if semantics:
        out["name"] = item["name"]
    out["shape"] = item["shape"]
    out["dimensions"] = {k: number(v) for k, v in item["dimensions"].items() if v is not None}
    out["position"] = {k: number(v) for k, v in item["position"].items()}
    out["yaw"] = number(item["yaw"])
    if semantics:
        out["color"] = [number(c, DECIMALS_COLOR) for c in item["color"]]
    return out


def missing_with_steps(plan: AssemblyPlan, blockset: BlockSet) -> list[dict[str, Any]]:
    """Each missing block as the inventory names it, with its 1-based plan step."""
    allocation = allocate(plan, blockset)
    return [{"name": b.instance, "step": b.index + 1} for b in allocation.blocks if b.missing]


def outcome(record: IterationRecord, blockset: BlockSet) -> dict[str, Any]:
    """What happened to one iteration's plan."""
    missing = missing_with_steps(record.plan, blockset)
    out: dict[str, Any] = {
        "missing_blocks": [f"{m['name']} (step {m['step']})" for m in missing],
        "stable_under_gravity": record.check.stable,
    }
    if record.build is not None:
        out["robot_build"] = {
            "success": record.build.success,
            "blocks_correct": record.build.blocks_correct,
            "blocks_total": record.build.blocks_total,
        }
    else:
        out["robot_build"] = None
    if record.failed:
        out["note"] = record.failed
    return out


def history_entry(record: IterationRecord, blockset: BlockSet) -> dict[str, Any]:
    feedback = record.feedback.model_dump() if record.feedback is not None else None
    return {
        "iteration": record.index,
        "plan": [compact_block(i + 1, b) for i, b in enumerate(record.plan.blocks)],
        "outcome": outcome(record, blockset),
        "feedback": feedback,
    }


def format_history(history: list[IterationRecord], blockset: BlockSet) -> str:
    """All previous iterations as JSON, one plan block per line so long plans stay legible."""
    if not history:
        return "[]"
    entries = [_format_entry(history_entry(r, blockset)) for r in history]
    return "[\n" + ",\n".join(entries) + "\n]"


def _format_entry(entry: dict[str, Any]) -> str:
    blocks = ",\n".join(f"      {json.dumps(b, ensure_ascii=False)}" for b in entry["plan"])
    lines = [
        "  {",
        f'    "iteration": {entry["iteration"]},',
        '    "plan": [',
        blocks,
        "    ],",
        f'    "outcome": {json.dumps(entry["outcome"], ensure_ascii=False)},',
        f'    "feedback": {_indented(entry["feedback"], "    ")}',
        "  }",
    ]
    return "\n".join(line for line in lines if line)


def _indented(value: Any, indent: str) -> str:
    text = json.dumps(value, ensure_ascii=False, indent=2)
    return text.replace("\n", "\n" + indent)
