"""Plans, check reports, iteration records and builds for the LLM agent tests."""

from __future__ import annotations

from pathlib import Path
from typing import Any

from PIL import Image

from idfra.agents.base import (
    BlockOutcome,
    BuildSummary,
    Feedback,
    IterationRecord,
)
from idfra.check import CheckReport
from idfra.outcome import Keyframe
from idfra.plan import AssemblyPlan, parse_plan
from tests.fake_openai_server import message_texts

LEGS = [(-32.5, 22.5), (32.5, 22.5), (-32.5, -22.5), (32.5, -22.5)]
NAMES = ["front_left_leg", "front_right_leg", "rear_left_leg", "rear_right_leg"]
SEMANTIC = [*NAMES, "torso_slab", "neck_column", "head_cube", "ossicone_extra"]


def block(name: str, dims: tuple[float, float, float], x: float, y: float, z: float | None):
    position = {"x": x, "y": y, **({"z": z} if z is not None else {})}
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "color": [0.8, 0.6, 0.2, 1.0],
        "position": position,
        "yaw": 0,
    }


def giraffe(with_z: bool) -> list[dict[str, Any]]:
    z = (lambda v: v) if with_z else (lambda v: None)
    blocks = [block(n, (25, 25, 50), x, y, z(25)) for n, (x, y) in zip(NAMES, LEGS, strict=True)]
    blocks.append(block("torso_slab", (90, 70, 20), 0, 0, z(60)))
    blocks.append(block("neck_column", (25, 25, 50), 32.5, 0, z(95)))
    blocks.append(block("head_cube", (25, 25, 25), 32.5, 0, z(132.5)))
    return blocks


def report(missing: list[str] = (), stable: bool | None = True) -> CheckReport:
    return CheckReport(
        ok=not missing and stable is True,
        schema_ok=True,
        stable=stable,
        stable_in_order=stable,
        max_displacement_mm=0.5 if stable else 40.0,
        missing_blocks=list(missing),
        blocks=[],
    )


def png(path: Path, shade: int) -> Path:
    Image.new("RGB", (16, 16), (shade, 120, 60)).save(path)
    return path


def record(
    index: int,
    plan: AssemblyPlan,
    *,
    missing: list[str] = (),
    stable: bool | None = True,
    build: BuildSummary | None = None,
    render: Path | None = None,
    feedback: Feedback | None = None,
) -> IterationRecord:
    return IterationRecord(
        index=index,
        plan=plan,
        check=report(missing, stable),
        build=build,
        render=render,
        feedback=feedback,
    )


def texts(request: dict[str, Any]) -> str:
    return "\n".join(message_texts(request))


def built(tmp_path: Path, plan: AssemblyPlan, placements: int, finals: int) -> BuildSummary:
    """A build as the executor reports it: placement keyframes, the final frame, views."""
    frames = [
        Keyframe(path=png(tmp_path / f"p{i}.png", i * 10), kind="placement", block_index=i)
        for i in range(placements)
    ]
    kinds = ["final", "view", "view"][:finals]
    frames += [
        Keyframe(path=png(tmp_path / f"f{i}.png", 200 + i), kind=kind)  # type: ignore[arg-type]
        for i, kind in enumerate(kinds)
    ]
    outcomes = [
        BlockOutcome(
            index=i,
            name=b.name,
            instance=f"25x25x50-cuboid_{i + 1}",
            planned_mm=(0, 0, 0),
            final_mm=(0, 0, 0),
            error_mm=3.0 if i != 5 else 41.0,
            orientation_error_rad=0.01,
            ok=i != 5,
        )
        for i, b in enumerate(plan.blocks[:placements])
    ]
    event = {"type": "knocked_over", "block": 10, "sim_time": 12.5, "detail": "neck_column tipped"}
    return BuildSummary(
        success=False,
        blocks_correct=placements - 1,
        blocks_total=placements,
        missing_blocks=["25x25x25-cuboid_7"],
        blocks=outcomes,
        events=[event],
        keyframes=frames,
    )


def plan_with_missing() -> AssemblyPlan:
    """Five loose cubes, the giraffe (one more cube), then a seventh cube: six exist."""
    pebbles = [block(f"pebble_{i}", (25, 25, 25), -95, -95 + 30 * i, 12.5) for i in range(5)]
    extra = block("ossicone_extra", (25, 25, 25), -40, 0, 12.5)
    return parse_plan([*pebbles, *giraffe(True), extra], source="test")
