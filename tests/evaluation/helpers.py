"""Inputs of the evaluation tests: a PNG, a hand-written run directory, the CLI."""

from __future__ import annotations

import json
import re
import subprocess
from pathlib import Path
from typing import Any

from PIL import Image

from tests.fake_openai_server import message_texts

BLOCK = {
    "name": "leg",
    "shape": "cuboid",
    "dimensions": {"x": 25, "y": 25, "z": 25},
    "color": [1, 1, 0, 1],
    "position": {"x": 0, "y": 0, "z": 12.5},
    "yaw": 0,
}


def write_png(path: Path, colour: tuple[int, int, int] = (200, 160, 40)) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    Image.new("RGB", (32, 32), colour).save(path)
    return path


def _write(path: Path, value: Any) -> None:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(value))


def write_run(root: Path) -> Path:
    """A two-iteration run in the RunStore layout: 0 built fine, 1 misses a block and fell."""
    iterations = []
    for index, (blocks, missing, stable, correct, text) in enumerate(
        [
            (3, [], True, 3, "Looks like a giraffe with a long neck. " * 5),
            (4, ["25x25x25-cuboid_7"], False, 2, "The neck fell over."),
        ]
    ):
        folder = root / "iterations" / f"{index:02d}"
        _write(folder / "plan.json", {"target": "giraffe", "blocks": [BLOCK] * blocks})
        _write(folder / "feedback.json", {"resemblance": text, "suggestions": []})
        failed = None if index == 0 else "replanner failed (test); kept the previous plan"
        _write(folder / "iteration.json", {"index": index, "failed": failed, "render": None})
        write_png(folder / "render.png", (40 * index, 120, 200))
        iterations.append(
            {
                "index": index,
                "plan": f"iterations/{index:02d}/plan.json",
                "missing_blocks": missing,
                "stable": stable,
                "execution": {
                    "success": correct == blocks,
                    "blocks_correct": correct,
                    "blocks_total": blocks,
                },
                "feedback": f"iterations/{index:02d}/feedback.json",
            }
        )
    _write(root / "final_plan.json", {"target": "giraffe", "blocks": [BLOCK] * 3})
    _write(
        root / "run.json",
        {
            "target": "giraffe",
            "blockset": "giraffe",
            "agent": "offline",
            "model": None,
            "seed": 0,
            "iterations": iterations,
            "selected_iteration": 0,
            "final_plan": "final_plan.json",
            "usage": {"calls": 0, "input_tokens": 0, "output_tokens": 0, "cost_usd": 0.0},
        },
    )
    return root


def shown_names(request: dict[str, Any]) -> list[str]:
    """The candidate names a recognition request lists (the first JSON list of its text)."""
    match = re.search(r"\[\".*?\"\]", message_texts(request, role="user")[0])
    assert match, "no name list in the request"
    return json.loads(match.group(0))


def ranking_with(target: str, rank: int):
    """A fake-server reply that puts ``target`` at ``rank`` (1 = best) among the names shown."""

    def reply(request: dict[str, Any]) -> str:
        others = [name for name in shown_names(request) if name != target]
        others.insert(rank - 1, target)
        return json.dumps({"ranking": others})

    return reply


def one_error_line(done: subprocess.CompletedProcess) -> str:
    assert done.returncode == 2, (done.stdout, done.stderr)
    assert "Traceback" not in done.stderr
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1, done.stderr
    return lines[0]
