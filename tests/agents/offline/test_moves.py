"""Each Replanner move on a minimal giraffe: four legs, a body, a neck and a head."""

from __future__ import annotations

import pytest

from idfra.agents.offline.moves import (
    ADD,
    RESIZE,
    add_part,
    change_variant,
    move_part,
    resize_part,
    swap_block,
)
from idfra.agents.offline.shapes import shape_spec_for
from idfra.blocks import load_blockset
from idfra.check import check_plan
from idfra.geometry import resolve_heights
from idfra.plan import AssemblyPlan
from idfra.shape import ShapeSpec

GIRAFFE = load_blockset("giraffe")  # 6 cubes 25 mm, 5 posts 25x25x50, 1 slab 90x70x20


def _block(name: str, dims: tuple, x: float, y: float) -> dict:
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": dict(zip("xyz", dims, strict=True)),
        "position": {"x": x, "y": y},
    }


def minimal() -> AssemblyPlan:
    legs = [(-30, -20), (30, -20), (-30, 20), (30, 20)]
    blocks = [_block(f"leg {k + 1}", (25, 25, 50), x, y) for k, (x, y) in enumerate(legs)]
    blocks += [
        _block("body", (90, 70, 20), 0, 0),
        _block("neck", (25, 25, 50), 32, 0),
        _block("head", (25, 25, 25), 32, 0),
    ]
    return resolve_heights(AssemblyPlan.model_validate({"target": "giraffe", "blocks": blocks}))


def spec() -> ShapeSpec:
    found = shape_spec_for("giraffe")
    assert found is not None
    return found


def _z(plan: AssemblyPlan, name: str) -> float:
    z = next(b.position.z for b in plan.blocks if b.name == name)
    assert z is not None
    return z


def test_add_part_puts_free_cubes_as_ears_on_the_head() -> None:
    s = spec()
    ears = s.part("ears")
    assert ears is not None
    moves = add_part(minimal(), GIRAFFE, s, ears)
    assert moves and all(m.kind == ADD for m in moves)
    plan = moves[0].plan
    added = [b for b in plan.blocks if b.name.startswith("ear")]
    assert added and all(b.position.z == pytest.approx(145 + 12.5) for b in added)
    assert moves[0].changed == tuple(range(7, 7 + len(added)))
    assert not check_plan(plan, GIRAFFE, physics=False).report.missing_blocks


def test_add_part_needs_its_anchor() -> None:
    s = spec()
    tail = s.part("tail")
    assert tail is not None
    no_body = minimal().model_copy(update={"blocks": minimal().blocks[:4]})
    assert add_part(no_body, GIRAFFE, s, tail) == []


def test_swap_turns_the_neck_post_into_a_cube_and_the_head_comes_down() -> None:
    moves = swap_block(minimal(), GIRAFFE, 5)
    (cube,) = [m for m in moves if "25x25x25" in m.label]
    assert cube.plan.blocks[5].extents_mm == (25, 25, 25)
    assert _z(cube.plan, "head") == pytest.approx(70 + 25 + 12.5)
    assert cube.changed == (5,)


def test_resize_extends_the_neck_under_the_head_and_can_shorten_it_again() -> None:
    s = spec()
    neck = s.part("neck")
    assert neck is not None
    moves = resize_part(minimal(), GIRAFFE, s, neck)
    longer = [m for m in moves if m.label.startswith("extend") and "25x25x25" in m.label]
    assert longer and all(m.kind == RESIZE for m in longer)
    plan = longer[0].plan
    assert [b.name for b in plan.blocks].count("neck") == 2
    assert _z(plan, "head") == pytest.approx(120 + 25 + 12.5)
    shorter = [m for m in resize_part(plan, GIRAFFE, s, neck) if m.label.startswith("shorten")]
    assert len(shorter) == 1 and _z(shorter[0].plan, "head") == pytest.approx(132.5)


def test_move_shifts_the_neck_and_what_rests_on_it_along_the_body() -> None:
    s = spec()
    neck = s.part("neck")
    assert neck is not None
    moves = move_part(minimal(), s, neck)
    back = next(m for m in moves if "(-8, +0)" in m.label)
    assert back.plan.blocks[5].position.x == pytest.approx(24)
    assert back.plan.blocks[6].position.x == pytest.approx(24)
    assert set(back.changed) == {5, 6}
    legs = s.part("legs")
    assert legs is not None and move_part(minimal(), s, legs) == []  # legs rest on the table


def test_change_variant_offers_only_designs_that_differ() -> None:
    other = minimal().model_copy(update={"blocks": minimal().blocks[:5]})
    moves = change_variant(minimal(), lambda: [("quadruped/0", minimal()), ("quadruped/1", other)])
    assert [m.label for m in moves] == ["change to variant quadruped/1"]


def test_ears_do_not_grow_by_stacking_one_on_the_other() -> None:
    s = spec()
    ears = s.part("ears")
    assert ears is not None
    with_ear = next(m.plan for m in add_part(minimal(), GIRAFFE, s, ears) if "1 x" in m.label)
    assert not [m for m in resize_part(with_ear, GIRAFFE, s, ears) if m.label.startswith("extend")]
