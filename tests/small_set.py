"""A block set of three blocks (two 25 mm cubes and one 90×70×20 slab): the smallest set the
offline designer builds a target from, for tests of the loop, the experiment and the stores
where the physics of a large build is not what is under test (a build of it takes about a
fifth of a giraffe's robot time), and a scripted model's answers for LLM runs on it."""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

SMALL_SET = {
    "small-25x25x25-cuboid": {
        "dimensions": {"x": 25, "y": 25, "z": 25}, "shape": "cuboid", "number_available": 2,
    },
    "large-90x70x20-cuboid": {
        "dimensions": {"x": 90, "y": 70, "z": 20}, "shape": "cuboid", "number_available": 1,
    },
}  # fmt: skip


def small_set_file(folder: Path) -> Path:
    """`SMALL_SET` written as ``folder/small.json`` (a block-set file, as a user passes one)."""
    path = folder / "small.json"
    path.write_text(json.dumps(SMALL_SET))
    return path


_FEEDBACK = {
    "unavailable_blocks": "none",
    "missing_block_impact": "none",
    "resemblance": "a slab on two legs",
    "suggestions": ["widen the legs"],
    "shape_score": 0.5,
}


def _design(with_z: bool) -> str:
    """Two cubes as legs under the slab (stable, three blocks)."""

    def block(name: str, size: tuple[int, int, int], x: float, z: float) -> dict[str, Any]:
        dims = dict(zip("xyz", size, strict=True))
        where = {"x": x, "y": 0, **({"z": z} if with_z else {})}
        return {"name": name, "shape": "cuboid", "dimensions": dims,
                "color": [0.6, 0.4, 0.2, 1], "position": where, "yaw": 0}  # fmt: skip

    blocks = [block("left leg", (25, 25, 25), -30, 12.5),
              block("right leg", (25, 25, 25), 30, 12.5),
              block("top", (90, 70, 20), 0, 35)]  # fmt: skip
    return json.dumps({"checks": [], "blocks": blocks})


def small_set_replies(request: dict[str, Any]) -> str:
    """Every model answer of both methods' LLM runs on `SMALL_SET` (any target), by the
    request alone: concurrent runs get the same answers."""
    from tests.fake_openai_server import last_user_text

    temperature = request.get("temperature")
    schema = json.dumps(request.get("response_format") or {})
    if temperature == 0.5:
        return _design(with_z=False)
    if temperature == 0.25:
        return _design(with_z=True)
    if temperature == 0.4:
        return json.dumps(_FEEDBACK)
    if "WinnerAnswer" in schema:
        return '{"winner": "A"}'
    if "1 to 5" in last_user_text(request):
        return json.dumps({"reason": "a flat top", "rating": 4})
    return json.dumps({"description": "a slab on legs", "guesses": ["table", "bench"]})
