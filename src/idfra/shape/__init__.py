"""The shape score: a rule-based proxy for resemblance, from the blocks as they stand.

Public API:
    ShapeSpec, PartSpec, ProportionSpec, parse_spec     what a good design has (data)
    BuiltBlock, poses_from_build, poses_from_plan       blocks where they stand
    score_shape(spec, blocks) -> ShapeScore             0-1, with a breakdown per part
    suggestions(result, spec, target, free)             concrete advice from a breakdown
    fits(block_type, fit)                               can a block make a part of that kind
"""

from __future__ import annotations

from idfra.shape.poses import BuiltBlock, poses_from_build, poses_from_plan
from idfra.shape.score import (
    PartScore,
    ProportionScore,
    ShapeScore,
    assign,
    block_noun,
    fits,
    score_shape,
    suggestions,
)
from idfra.shape.spec import PartSpec, ProportionSpec, ShapeSpec, normalise_name, parse_spec

__all__ = [
    "BuiltBlock",
    "PartScore",
    "PartSpec",
    "ProportionScore",
    "ProportionSpec",
    "ShapeScore",
    "ShapeSpec",
    "assign",
    "block_noun",
    "fits",
    "normalise_name",
    "parse_spec",
    "poses_from_build",
    "poses_from_plan",
    "score_shape",
    "suggestions",
]
