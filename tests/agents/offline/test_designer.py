"""The offline Designer: a buildable plan for any target name and any block set."""

from __future__ import annotations

import pytest

from idfra.agents.base import Context
from idfra.agents.offline import OfflineDesigner, archetype_for, offline_agents
from idfra.agents.offline.scene import GAP_MM, MAX_TOP_MM
from idfra.blocks import PAPER_TARGETS, Shape, load_blockset, parse_blockset
from idfra.check import check_plan
from idfra.config import BUILD_AREA_HALF_MM
from idfra.geometry import footprint
from idfra.inventory import allocate
from tests.plans import cuboid
from tests.plans import plan as make_plan


def assert_buildable(plan, blockset, min_blocks: int = 5) -> None:
    result = check_plan(plan, blockset)
    report = result.report
    assert report.missing_blocks == []
    assert report.ok, result.details
    assert report.stable_in_order is True
    assert len(plan.blocks) >= min(min_blocks, blockset.total_blocks)
    for block in plan.blocks:
        x0, y0, x1, y1 = footprint(block).bounds
        assert max(abs(x0), abs(y0), abs(x1), abs(y1)) <= BUILD_AREA_HALF_MM
    assert max(b.position.z + b.extents_mm[2] / 2 for b in result.plan.blocks) <= MAX_TOP_MM


@pytest.mark.parametrize(("target", "set_name"), PAPER_TARGETS)
def test_paper_target_gets_a_buildable_plan_of_five_or_more_blocks(target, set_name):
    blockset = load_blockset(set_name)
    plan = offline_agents().designer.design(Context(target=target, blockset=blockset))
    assert_buildable(plan, blockset)
    assert plan.target == target
    assert all(b.name for b in plan.blocks)
    assert all(0.0 <= c <= 1.0 for b in plan.blocks for c in b.color)


@pytest.mark.parametrize(
    ("target", "set_name"),
    [
        ("quokka xyz", "giraffe"),
        ("lighthouse", "printed"),
        ("dragon", "mixed"),
        ("wedding cake", "weddingcake"),
    ],
)
def test_unlisted_or_other_targets_pass_the_same_physical_bars(target, set_name):
    blockset = load_blockset(set_name)
    plan = OfflineDesigner().design(Context(target=target, blockset=blockset))
    assert_buildable(plan, blockset)


def test_unknown_name_falls_back_to_the_generic_composition():
    assert archetype_for("zxqv flurble") == "monument"


def test_design_is_deterministic():
    blockset = load_blockset("giraffe")
    ctx = Context(target="giraffe", blockset=blockset)
    first = OfflineDesigner(seed=3).design(ctx).to_json()
    assert OfflineDesigner(seed=3).design(ctx).to_json() == first


def test_no_block_type_is_used_more_often_than_it_exists():
    blockset = load_blockset("giraffe")
    plan = OfflineDesigner().design(Context(target="giraffe", blockset=blockset))
    allocation = allocate(plan, blockset)
    assert allocation.missing_blocks == []
    assert sum(b.needs_reorientation for b in allocation.blocks) == 0  # native orientations


def test_cylinders_stay_upright_and_neighbours_keep_a_gap():
    blockset = load_blockset("burger")
    plan = OfflineDesigner().design(Context(target="burger", blockset=blockset))
    resolved = check_plan(plan, blockset).plan
    allocation = allocate(resolved, blockset)
    cylinders = [
        alloc
        for alloc, block in zip(allocation.blocks, resolved.blocks, strict=True)
        if block.shape is Shape.CYLINDER
    ]
    assert cylinders, "the burger set's buns and patties are cylinders"
    assert not any(c.missing or c.needs_reorientation for c in cylinders)
    # blocks side by side at overlapping heights are at least the gap apart
    blocks = resolved.blocks
    for i, a in enumerate(blocks):
        for b in blocks[i + 1 :]:
            low = max(a.position.z - a.extents_mm[2] / 2, b.position.z - b.extents_mm[2] / 2)
            high = min(a.position.z + a.extents_mm[2] / 2, b.position.z + b.extents_mm[2] / 2)
            if high - low > 1.0:
                assert footprint(a).distance(footprint(b)) >= GAP_MM - 0.01


def test_a_set_of_two_blocks_gets_a_plan_of_what_fits():
    blockset = parse_blockset(
        {
            "post": {
                "shape": "cuboid",
                "dimensions": {"x": 15, "y": 15, "z": 90},
                "number_available": 1,
            },
            "slab": {
                "shape": "cuboid",
                "dimensions": {"x": 200, "y": 200, "z": 5},
                "number_available": 1,
            },
        },
        name="odd",
        source="test",
    )
    plan = OfflineDesigner().design(Context(target="giraffe", blockset=blockset))
    assert 1 <= len(plan.blocks) <= 2
    assert check_plan(plan, blockset).report.ok


def test_a_single_cube_is_the_last_resort():
    blockset = parse_blockset(
        {
            "cube": {
                "shape": "cuboid",
                "dimensions": {"x": 30, "y": 30, "z": 30},
                "number_available": 1,
            }
        },
        name="one",
        source="test",
    )
    plan = OfflineDesigner().design(Context(target="Eiffel Tower", blockset=blockset))
    assert len(plan.blocks) == 1
    assert check_plan(plan, blockset).report.ok


def test_seed_picks_another_variant_of_the_archetype():
    giraffe = load_blockset("giraffe")
    designs = [OfflineDesigner(seed=seed).design_for("giraffe", giraffe) for seed in (0, 1, 3)]
    assert designs[0] == designs[2]  # three variants: seed 3 comes round to seed 0's
    assert designs[1] != designs[0]
    for plan in designs[:2]:
        assert_buildable(plan, giraffe)


def test_designer_sheds_a_placement_the_lessons_saw_fail_twice(tmp_path):
    from idfra.blocks import load_blockset
    from idfra.lessons import Evidence, LessonStore, Observation, placements
    from idfra.lessons.patterns import TOPPLED

    giraffe = load_blockset("giraffe")
    plain = OfflineDesigner().design_for("giraffe", giraffe)
    tail = next(i for i, b in enumerate(plain.blocks) if b.name == "tail")
    cube_on_body = placements(plain)[tail].key
    store = LessonStore(tmp_path / "lessons.sqlite")
    for iteration in range(2):
        evidence = Evidence("giraffe", "earlier", iteration, 8, "tail", "toppled")
        store.record([Observation(f"toppled|{cube_on_body}", TOPPLED, "a cube toppled",
                                  cube_on_body, (), evidence)])  # fmt: skip
    learned = OfflineDesigner(lessons=store).design_for("giraffe", giraffe)
    assert cube_on_body not in {p.key for p in placements(learned)}
    assert len(learned.blocks) >= 5


def test_a_composition_with_an_unreachable_block_is_taken_in_the_suggested_order():
    printed = load_blockset("printed")
    arch = make_plan(
        cuboid(-37.5, 0, 25, (25, 25, 50), name="left"),
        cuboid(37.5, 0, 25, (25, 25, 50), name="right"),
        cuboid(0, 0, 62.5, (100, 25, 25), name="lintel"),
        cuboid(0, 0, 25, (25, 25, 50), name="infill"),
    )
    ordered = OfflineDesigner._buildable_order(arch, printed)
    assert ordered is not None
    assert [b.name for b in ordered.blocks] == ["left", "right", "infill", "lintel"]
    assert OfflineDesigner._buildable_order(ordered, printed) is ordered
    # the infill off-centre under the lintel: no order both reachable and stable
    lopsided = make_plan(cuboid(0, 0, 62.5, (100, 25, 25)), cuboid(30, 0, 25, (25, 25, 50)))
    assert OfflineDesigner._buildable_order(lopsided, printed) is None
