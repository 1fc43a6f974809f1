"""Block types by role: the shape tests and the pickers."""

from __future__ import annotations

from idfra.agents.offline.orientations import long_x
from idfra.agents.offline.roles import (
    is_beam,
    is_compact,
    is_cube,
    is_flat,
    is_panel,
    is_upright,
    pick_beam,
    pick_cube,
    pick_deck,
    pick_legs,
    pick_post,
)
from idfra.agents.offline.scene import Scene
from tests.agents.offline.blocksets import cuboids

SET = cuboids(
    cube=(25, 25, 25, 4),
    post=(25, 25, 50, 4),
    beam=(100, 25, 25, 1),
    slab=(90, 70, 20, 1),
    panel=(140, 20, 80, 1),
    big_cube=(40, 40, 40, 1),
)


def kind(key: str):
    return next(t for t in SET.types if t.key == key)


def test_each_shape_reads_as_its_role():
    assert is_cube(kind("cube")) and is_compact(kind("cube"))
    assert is_upright(kind("post")) and not is_cube(kind("post"))
    assert is_beam(kind("beam")) and not is_panel(kind("beam"))
    assert is_panel(kind("panel")) and not is_beam(kind("panel"))
    assert is_flat(kind("slab")) and not is_flat(kind("cube"))
    assert not is_compact(kind("panel"))


def test_pickers_choose_by_role_and_size():
    scene = Scene(SET, "thing")
    assert pick_deck(scene).key == "slab"
    assert pick_deck(scene, exclude=("slab",)) is None
    assert pick_beam(scene).key == "beam"
    assert pick_beam(scene, max_length=90) is None
    assert pick_cube(scene).key == "cube"
    assert pick_cube(scene, largest=True).key == "big_cube"
    assert pick_post(scene).key == "post"
    assert pick_post(scene, n=5) is None


def test_legs_fit_under_what_they_carry_and_come_in_the_count_asked():
    scene = Scene(SET, "thing")
    deck = long_x(kind("slab"))
    assert pick_legs(scene, 4, deck).key == "post"
    assert pick_legs(scene, 4, deck, prefer_short=True).key == "cube"
    assert pick_legs(scene, 5, deck) is None
    narrow = long_x(kind("beam"))  # 25 mm deep: half of it is too narrow for any leg here
    assert pick_legs(scene, 1, narrow) is None
