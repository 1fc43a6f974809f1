"""The scene: exact placements, refusals the robot could not build, and the pool."""

from __future__ import annotations

import pytest

from idfra.agents.offline.orientations import native
from idfra.agents.offline.scene import GAP_MM, Scene, Unbuildable, spread
from idfra.config import BUILD_AREA_HALF_MM
from idfra.geometry import GROUND
from tests.agents.offline.blocksets import cuboids


def scene_of(**types) -> Scene:
    return Scene(cuboids(**types), "thing")


def part(scene: Scene, key: str):
    return native(next(t for t in scene.blockset.types if t.key == key))


def test_a_block_comes_to_rest_on_what_is_below_it():
    scene = scene_of(slab=(90, 70, 20, 1), cube=(25, 25, 25, 1))
    slab = scene.put(part(scene, "slab"), 0.0, 0.0, "deck", "deck")
    cube = scene.put(part(scene, "cube"), 10.0, 0.0, "head", "head", on=slab)
    assert slab.z == pytest.approx(10.0)
    assert cube.bottom == pytest.approx(slab.top)
    assert [b.name for b in scene.plan().blocks] == ["deck", "head"]


def test_placements_the_robot_could_not_build_are_refused():
    scene = scene_of(cube=(25, 25, 25, 3), post=(20, 20, 90, 3))
    cube = part(scene, "cube")
    with pytest.raises(Unbuildable, match="build area"):
        scene.put(cube, BUILD_AREA_HALF_MM, 0.0, "edge", "detail")
    first = scene.put(cube, 0.0, 0.0, "a", "detail")
    with pytest.raises(Unbuildable, match="too close"):
        scene.put(cube, 25.0 + GAP_MM / 2.0, 0.0, "b", "detail")
    with pytest.raises(Unbuildable, match="off its support"):
        scene.put(cube, 20.0, 0.0, "c", "detail")
    with pytest.raises(Unbuildable, match="table"):
        scene.put(cube, 0.0, 0.0, "d", "detail", on=GROUND)
    post = part(scene, "post")
    scene.put(post, 0.0, 0.0, "p1", "column", on=first)
    scene.put(post, 0.0, 0.0, "p2", "column")
    with pytest.raises(Unbuildable, match="too tall"):
        scene.put(post, 0.0, 0.0, "p3", "column")


def test_the_pool_runs_out_and_refills_when_the_last_block_goes():
    scene = scene_of(cube=(25, 25, 25, 1))
    cube = part(scene, "cube")
    scene.put(cube, 0.0, 0.0, "a", "detail")
    assert scene.try_put(cube, 60.0, 0.0, "b", "detail") is None
    scene.remove_last()
    assert scene.placed == []
    assert scene.try_put(cube, 60.0, 0.0, "b", "detail") is not None


def test_theme_colours_win_over_role_colours():
    plain = Scene(cuboids(cube=(25, 25, 25, 1)), "teapot")
    themed = Scene(cuboids(cube=(25, 25, 25, 1)), "giraffe")
    assert plain.color("leg") != themed.color("leg")
    assert plain.color("no such role") == themed.color("no such role")


def test_spread_centres_evenly_about_zero():
    assert spread(1, 100.0) == [0.0]
    assert spread(3, 100.0) == [-50.0, 0.0, 50.0]
