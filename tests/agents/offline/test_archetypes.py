"""The archetype registry, each archetype's proportions, and the builders' word use."""

from __future__ import annotations

import ast
import contextlib
import dataclasses
from pathlib import Path

import pytest

from idfra.agents.offline import archetypes as registry
from idfra.agents.offline.archetypes import ARCHETYPES, FALLBACKS, Archetype, animals, misc
from idfra.agents.offline.colors import BURGER_LAYERS
from idfra.agents.offline.keywords import FALLBACK, SYNONYMS, TRAITS
from idfra.agents.offline.scene import Scene, Unbuildable
from idfra.blocks import load_blockset

# the bundled block set each archetype is best shown on
SHOWN_ON = {
    "quadruped": "giraffe",
    "tower": "eiffel_tower",
    "table": "dining",
    "house": "house",
    "bridge": "bridge",
    "stack": "burger",
    "boat": "ship",
    "vehicle": "mixed",
    "humanoid": "robot",
    "domed": "tajmahal",
    "seat": "couch",
    "fan": "ceilingfan",
    "garden": "jungle",
    "piano": "piano",
    "fish": "shark",
    "monument": "mixed",
}


def test_every_archetype_the_keywords_name_is_registered_once():
    assert set(ARCHETYPES) == set(SYNONYMS) | {FALLBACK}
    assert all(name == a.name for name, a in ARCHETYPES.items())
    assert [label for label, _ in FALLBACKS][-1] == "single block"


@pytest.mark.parametrize("name", sorted(ARCHETYPES))
def test_each_archetype_has_frozen_named_proportions(name):
    proportions = ARCHETYPES[name].proportions
    assert dataclasses.is_dataclass(proportions)
    assert dataclasses.fields(proportions)
    field = dataclasses.fields(proportions)[0].name
    with pytest.raises(dataclasses.FrozenInstanceError):
        setattr(proportions, field, 0)


@pytest.mark.parametrize("name", sorted(ARCHETYPES))
def test_every_variant_builds_on_its_block_set(name):
    archetype = ARCHETYPES[name]
    blockset = load_blockset(SHOWN_ON[name])
    for variant in range(archetype.variants):
        scene = Scene(blockset, name)
        with contextlib.suppress(Unbuildable):
            archetype.build(scene, variant)
        assert len(scene.placed) >= 3, (name, variant)


def test_a_builder_reads_its_proportions(monkeypatch):
    blockset = load_blockset("sheep")

    def part_names() -> set[str]:
        scene = Scene(blockset, "cow")
        animals.quadruped(scene, 0)
        return {p.name for p in scene.placed}

    assert {"neck", "head", "tail"} <= part_names()
    no_limbs = dataclasses.replace(animals.QUADRUPED_PROPORTIONS, limb_width_ratio=0.0)
    monkeypatch.setattr(animals, "QUADRUPED_PROPORTIONS", no_limbs)
    names = part_names()  # no cube is narrow enough for a neck, a head or a tail now
    assert "body" in names and not {"neck", "head", "tail"} & names


def test_an_archetype_needs_a_variant():
    with pytest.raises(ValueError, match="at least 1 variant"):
        Archetype("x", animals.fish, 0, animals.FISH_PROPORTIONS)


def test_builders_name_target_words_only_through_the_trait_table():
    """No word list inside the builders: a target is read through ``has_trait`` alone."""
    for path in Path(registry.__file__).parent.glob("*.py"):
        tree = ast.parse(path.read_text(encoding="utf-8"))
        for node in ast.walk(tree):
            if isinstance(node, ast.Call) and getattr(node.func, "id", None) == "has_trait":
                trait = node.args[1]
                assert isinstance(trait, ast.Constant) and trait.value in TRAITS, path.name
            if isinstance(node, ast.Attribute) and node.attr == "target":
                parents = [
                    p
                    for p in ast.walk(tree)
                    if isinstance(p, ast.Call)
                    and getattr(p.func, "id", None) == "has_trait"
                    and node in p.args
                ]
                assert parents, f"{path.name}:{node.lineno} reads the target outside has_trait"


def test_a_burger_is_a_bottom_bun_fillings_and_a_top_bun():
    scene = Scene(load_blockset("burger"), "cheeseburger")
    misc.stack(scene, 0)
    names = [p.name for p in scene.placed]
    fillings = {name for name, _ in BURGER_LAYERS[1:]}
    assert names[0] == "bottom bun"
    assert "top bun" in names[-2:]
    assert len(names) >= 4 and set(names[1:-2]) <= fillings and names[1] in fillings
