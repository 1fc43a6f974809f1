"""Every archetype's shape data, and per-target proportions."""

from __future__ import annotations

from idfra.agents.offline.shapes import shape_archetypes, shape_spec


def test_sheep_has_its_own_neck_range() -> None:
    giraffe_spec, sheep_spec = shape_spec("quadruped", "giraffe"), shape_spec("quadruped", "sheep")
    assert giraffe_spec is not None and sheep_spec is not None
    assert giraffe_spec.proportions[0].range != sheep_spec.proportions[0].range


def test_every_archetype_has_a_valid_spec() -> None:
    from idfra.agents.offline.archetypes import ARCHETYPES

    assert set(ARCHETYPES) <= set(shape_archetypes())
    for name in shape_archetypes():
        assert shape_spec(name) is not None
