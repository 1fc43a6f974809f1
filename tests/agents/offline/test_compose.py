"""The shared compositions: a deck on legs, a column, a ring on top, ground fill."""

from __future__ import annotations

import pytest

from idfra.agents.offline.compose import (
    column,
    deck_on_legs,
    fill_ground,
    leg_offsets,
    on_ground_free,
    ring_on,
)
from idfra.agents.offline.orientations import long_x, native
from idfra.agents.offline.scene import GAP_MM, Scene, Unbuildable
from tests.agents.offline.blocksets import cuboids


def kind(scene: Scene, key: str):
    return next(t for t in scene.blockset.types if t.key == key)


def test_a_deck_stands_on_four_legs_under_its_corners():
    scene = Scene(cuboids(slab=(90, 70, 20, 1), post=(20, 20, 50, 4)), "table")
    deck = long_x(kind(scene, "slab"))
    top = deck_on_legs(scene, deck, deck_name="top", deck_role="deck")
    legs = scene.placed[:-1]
    assert len(legs) == 4 and scene.placed[-1] is top
    assert top.bottom == pytest.approx(50.0)
    assert {(leg.x > 0, leg.y > 0) for leg in legs} == {(a, b) for a in (0, 1) for b in (0, 1)}
    assert all(abs(leg.x) + leg.part.dx / 2.0 <= deck.dx / 2.0 for leg in legs)


def test_a_deck_takes_two_legs_when_four_are_not_there():
    scene = Scene(cuboids(slab=(90, 70, 20, 1), post=(20, 20, 50, 2)), "table")
    deck_on_legs(scene, long_x(kind(scene, "slab")), deck_name="top", deck_role="deck")
    assert [p.name for p in scene.placed] == ["left leg", "right leg", "top"]


def test_no_legs_is_unbuildable_and_leaves_the_scene_empty():
    scene = Scene(cuboids(slab=(90, 70, 20, 1), post=(20, 20, 50, 1)), "table")
    with pytest.raises(Unbuildable, match="no legs"):
        deck_on_legs(scene, long_x(kind(scene, "slab")), deck_name="top", deck_role="deck")
    assert scene.placed == []


def test_legs_keep_a_gap_even_under_a_small_deck():
    scene = Scene(cuboids(slab=(40, 40, 10, 1), cube=(15, 15, 15, 4)), "t")
    offsets = leg_offsets(native(kind(scene, "slab")), native(kind(scene, "cube")), 4)
    xs = sorted({x for x, _ in offsets})
    assert xs[1] - xs[0] - 15.0 >= GAP_MM


def test_a_column_stacks_at_one_spot_up_to_its_cap():
    scene = Scene(cuboids(cube=(30, 30, 30, 6)), "tower")
    placed = column(scene, 0.0, 0.0, names=["base", "top"], role="column", max_blocks=3)
    assert [p.name for p in placed] == ["base", "top", "top"]
    assert [p.bottom for p in placed] == pytest.approx([0.0, 30.0, 60.0])


def test_a_ring_stands_on_the_surface_it_was_given():
    scene = Scene(cuboids(slab=(90, 90, 20, 1), cube=(15, 15, 15, 4)), "cake")
    slab = scene.put(native(kind(scene, "slab")), 0.0, 0.0, "layer", "layer")
    ring = ring_on(scene, slab, [kind(scene, "cube")], name="candle", role="detail")
    assert len(ring) == 4
    assert all(c.bottom == pytest.approx(slab.top) for c in ring)


def test_ground_fill_adds_blocks_on_the_table_until_enough():
    scene = Scene(cuboids(cube=(25, 25, 25, 5)), "thing")
    assert on_ground_free(scene, native(kind(scene, "cube")), "a", "detail") is not None
    fill_ground(scene, 4)
    assert len(scene.placed) == 4
    assert all(p.bottom == pytest.approx(0.0) for p in scene.placed)
