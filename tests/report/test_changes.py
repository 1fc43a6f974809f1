"""What the Replanner changed, as the report lists it."""

from __future__ import annotations

from idfra.plan import parse_plan
from idfra.report.changes import MOVE_TOL_MM, plan_changes


def plan(*blocks: dict) -> object:
    return parse_plan(list(blocks), source="test")


def cube(name: str, x: float = 0.0, color: tuple = (1, 0, 0, 1), size: float = 25) -> dict:
    return {
        "name": name,
        "shape": "cuboid",
        "dimensions": {"x": size, "y": size, "z": size},
        "color": list(color),
        "position": {"x": x, "y": 0, "z": size / 2},
        "yaw": 0,
    }


def test_added_removed_moved_recoloured_and_resized_blocks_are_named():
    before = plan(cube("leg"), cube("neck", x=50), cube("tail", x=-50), cube("head", x=80))
    after = plan(
        cube("leg", x=MOVE_TOL_MM + 1),
        cube("neck", x=50, color=(0, 0, 1, 1)),
        cube("head", x=80, size=50),
        cube("horn", x=100),
    )
    changes = plan_changes(before, after)
    assert changes.added == ["horn"]
    assert changes.removed == ["tail"]
    # the head grew from 25 to 50 mm, so its centre rose 12.5 mm as well
    assert [(m.name, m.distance_mm) for m in changes.moved] == [
        ("leg", MOVE_TOL_MM + 1),
        ("head", 12.5),
    ]
    assert changes.recoloured == ["neck"]
    assert changes.resized == ["head"]
    assert not changes.unchanged


def test_a_small_nudge_is_not_a_move_and_repeated_names_pair_in_order():
    before = plan(cube("spot", x=0), cube("spot", x=40))
    after = plan(cube("spot", x=MOVE_TOL_MM - 1), cube("spot", x=40), cube("spot", x=80))
    changes = plan_changes(before, after)
    assert changes.moved == []
    assert changes.added == ["spot"]
    assert changes.removed == []


def test_the_same_plan_is_unchanged():
    same = plan(cube("leg"), cube("neck", x=50))
    assert plan_changes(same, same).unchanged


def test_changes_exactly_at_each_tolerance_do_not_count():
    before = plan(cube("a"), cube("b", x=50), cube("c", x=100))
    after = plan(
        cube("a", x=MOVE_TOL_MM),  # exactly 5 mm: not moved
        cube("b", x=50, color=(1, 0.02, 0, 1)),  # one channel exactly 0.02 apart: same colour
        {**cube("c", x=100), "dimensions": {"x": 25.5, "y": 25, "z": 25}},  # 0.5 mm: same size
    )
    changes = plan_changes(before, after)
    assert changes.unchanged, changes


def test_a_move_is_rounded_to_a_tenth_and_blocks_after_an_added_one_are_compared():
    before = plan(cube("a"), cube("b", x=50))
    after = plan(cube("a"), cube("new", x=200), cube("b", x=62.34))
    changes = plan_changes(before, after)
    assert changes.added == ["new"]
    assert [(m.name, m.distance_mm) for m in changes.moved] == [("b", 12.3)]


def test_unnamed_blocks_are_labelled_by_their_place_in_the_plan():
    def unnamed(x: float) -> dict:
        block = cube("", x=x)
        del block["name"]
        return block

    before = plan(unnamed(0), unnamed(50), unnamed(100))
    after = plan(unnamed(0), unnamed(70))
    changes = plan_changes(before, after)
    assert [(m.name, m.distance_mm) for m in changes.moved] == [("block 2", 20.0)]
    assert changes.removed == ["block 3"] and changes.added == []
