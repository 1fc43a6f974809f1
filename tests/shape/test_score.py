"""The shape score on hand-made giraffes: good, with a toppled neck, without legs."""

from __future__ import annotations

import pytest

from idfra.agents.offline.shapes import shape_spec_for
from idfra.blocks import load_blockset
from idfra.plan import AssemblyPlan
from idfra.shape import poses_from_build, poses_from_plan, score_shape, suggestions
from tests.agents.builds import outcome

LEGS = [(-30, -20), (30, -20), (-30, 20), (30, 20)]


def _block(name: str, dims: tuple, x: float, y: float) -> dict:
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "position": {"x": x, "y": y},
    }


def giraffe(*, legs: bool = True, neck_blocks: int = 3) -> AssemblyPlan:
    blocks = [_block(f"leg {k + 1}", (25, 25, 50), x, y) for k, (x, y) in enumerate(LEGS)]
    if not legs:
        blocks = []
    blocks.append(_block("body", (90, 70, 20), 0, 0))
    blocks += [_block("neck", (25, 25, 50 if k == 0 else 25), 32, 0) for k in range(neck_blocks)]
    blocks += [_block("head", (25, 25, 25), 32, 0), _block("tail", (25, 25, 25), -32, 0)]
    return AssemblyPlan.model_validate({"target": "giraffe", "blocks": blocks})


def _as_built(plan: AssemblyPlan, fell: set[int]) -> list:
    """Outcomes: the blocks in ``fell`` lie on the table beside the body, tipped 90°."""
    out = []
    for b in poses_from_plan(plan):
        if b.index in fell:
            out.append(outcome(b.index, b.name, b.centre, (80, 40, 12.5), turned_rad=1.57))
        else:
            out.append(outcome(b.index, b.name, b.centre, b.centre))
    return out


def test_good_giraffe_scores_high_and_every_required_part_is_in_place() -> None:
    spec = shape_spec_for("giraffe")
    assert spec is not None
    result = score_shape(spec, poses_from_plan(giraffe()))
    parts = {p.name: p for p in result.parts}
    assert result.score >= 0.9
    assert all(parts[n].score == 1.0 for n in ("legs", "body", "neck", "head", "tail"))
    neck = next(q for q in result.proportions if q.name.startswith("neck"))
    assert neck.value == pytest.approx(100 / 50) and neck.score == 1.0


def test_toppled_neck_lowers_the_score_from_the_build_poses() -> None:
    spec = shape_spec_for("giraffe")
    assert spec is not None
    plan = giraffe()
    good = score_shape(spec, poses_from_build(plan, _as_built(plan, set())))
    neck_steps = {i for i, b in enumerate(plan.blocks) if b.name in ("neck", "head")}
    toppled = score_shape(spec, poses_from_build(plan, _as_built(plan, neck_steps)))
    assert toppled.score < good.score - 0.2
    parts = {p.name: p for p in toppled.parts}
    assert parts["neck"].in_place == 0 and parts["neck"].found == 3
    assert parts["head"].score == 0.0
    advice = suggestions(toppled, spec, "giraffe")
    assert any(a.startswith("steady the neck: 3 of its 3 blocks toppled") for a in advice)


def test_giraffe_without_legs_loses_the_legs_and_the_body_rests_wrong() -> None:
    spec = shape_spec_for("giraffe")
    assert spec is not None
    result = score_shape(spec, poses_from_plan(giraffe(legs=False)))
    parts = {p.name: p for p in result.parts}
    assert parts["legs"].score == 0.0 and parts["body"].rests_ok is False
    assert result.score < 0.6
    advice = suggestions(result, spec, "giraffe")
    assert "add the legs: no block of the plan is named for it" in advice


def test_short_neck_advice_names_the_measured_ratio_and_the_range() -> None:
    spec = shape_spec_for("giraffe")
    assert spec is not None
    result = score_shape(spec, poses_from_plan(giraffe(neck_blocks=1)))
    advice = suggestions(result, spec, "giraffe")
    assert "the neck height is 1.0x the legs height; a giraffe's is 1.5-3x" in advice


def test_unused_cubes_are_offered_for_a_missing_detail() -> None:
    spec = shape_spec_for("giraffe")
    assert spec is not None
    cube = next(t for t in load_blockset("giraffe").types if t.extents_mm == (25, 25, 25))
    result = score_shape(spec, poses_from_plan(giraffe()))
    advice = suggestions(result, spec, "giraffe", free=[(cube, 2)])
    assert "2 unused 25 mm cubes could make the ears" in advice
