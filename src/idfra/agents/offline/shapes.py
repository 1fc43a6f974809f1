"""What a good design of each archetype has, for a target name.

The data lives beside the archetypes (``archetypes/shapes.toml``): one table per
archetype, with per-target proportion overrides.
"""

from __future__ import annotations

import tomllib
from functools import cache
from importlib import resources
from typing import Any

from idfra.agents.base import IterationRecord
from idfra.agents.offline.keywords import archetype_for, normalise
from idfra.shape import (
    ShapeScore,
    ShapeSpec,
    normalise_name,
    parse_spec,
    poses_from_build,
    poses_from_plan,
    score_shape,
)

SHAPES_FILE = "shapes.toml"


@cache
def _shape_data() -> dict[str, Any]:
    source = resources.files("idfra.agents.offline.archetypes").joinpath(SHAPES_FILE)
    text = source.read_text("utf-8")
    return tomllib.loads(text)


def shape_archetypes() -> list[str]:
    return sorted(_shape_data())


def shape_spec(archetype: str, target: str = "") -> ShapeSpec | None:
    """The archetype's spec, with the proportions of a target word it names."""
    raw = _shape_data().get(archetype)
    if raw is None:
        return None
    return parse_spec(archetype, raw, normalise_name(normalise(target)))


def shape_spec_for(target: str) -> ShapeSpec | None:
    """The spec of the archetype the target name asks for."""
    return shape_spec(archetype_for(target), target)


def record_shape(target: str, record: IterationRecord) -> ShapeScore | None:
    """An iteration's shape score: from the poses the robot's build left when there was
    one (a toppled neck lowers it), else from the plan's poses."""
    spec = shape_spec_for(target)
    if spec is None:
        return None
    if record.build is not None:
        return score_shape(spec, poses_from_build(record.plan, record.build.blocks))
    return score_shape(spec, poses_from_plan(record.plan))
