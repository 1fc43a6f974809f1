"""Failure patterns: a block's size as placed, its yaw and what it stood on, normalised."""

from __future__ import annotations

from idfra.blocks import load_blockset
from idfra.lessons import observe, placements
from idfra.lessons.patterns import MISSING, OVERUSED
from idfra.plan import AssemblyPlan


def _block(name: str, dims: tuple, x: float, y: float, yaw: float = 0.0) -> dict:
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "position": {"x": x, "y": y},
        "yaw": yaw,
    }


def test_unknown_and_overused_block_types_are_set_lessons() -> None:
    house = load_blockset("house")
    plan = AssemblyPlan.model_validate(
        {"blocks": [_block("odd", (33, 33, 10), -60, 0)]
         + [_block(f"cube {k}", (25, 25, 25), -30 + 30 * k, 60) for k in range(5)]}
    )  # fmt: skip
    seen = observe(plan, house, run="r", iteration=0)
    assert [o.kind for o in seen] == [MISSING, OVERUSED]
    assert seen[0].text == "block type 10x33x33-cuboid does not exist in set house"


def test_yaw_is_part_of_a_plank_pattern_but_not_of_a_cube() -> None:
    plan = AssemblyPlan.model_validate(
        {"blocks": [_block("p", (100, 20, 20), 0, 0, yaw=45), _block("c", (25, 25, 25), 0, 80, 45)]}
    )
    keys = [p.key for p in placements(plan)]
    assert "yaw 45" in keys[0] and "yaw 0" in keys[1]


def test_a_cube_centred_on_a_cube_is_not_the_pattern_of_one_at_its_edge() -> None:
    plan = AssemblyPlan.model_validate(
        {"blocks": [_block("base", (25, 25, 25), 0, 0), _block("centred", (25, 25, 25), 0, 0),
                    _block("base 2", (25, 25, 25), 60, 0), _block("edge", (25, 25, 25), 69, 0)]}
    )  # fmt: skip
    where = placements(plan)
    assert where[1].key.endswith("margin 10") and where[3].key.endswith("margin 0")
    assert where[1].key != where[3].key and "near its edge" in where[3].text
