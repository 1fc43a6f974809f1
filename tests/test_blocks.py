import json
from pathlib import Path

import pytest

from idfra.blocks import Shape, bundled_names, load_blockset
from idfra.errors import BlockSetError

PAPER_SETS = [
    "bridge",
    "burger",
    "ceilingfan",
    "couch",
    "dining",
    "eiffel_tower",
    "giraffe",
    "house",
    "jungle",
    "piano",
    "robot",
    "shark",
    "sheep",
    "ship",
    "tajmahal",
    "birthdaycake",
    "conftable",
    "mixed",
    "roundtable",
    "sidetable",
    "weddingcake",
    "printed",
]


def test_every_paper_block_set_is_bundled():
    assert set(PAPER_SETS) <= set(bundled_names())


@pytest.mark.parametrize("name", PAPER_SETS)
def test_bundled_keys_agree_with_dimensions(name, recwarn):
    block_set = load_blockset(name)
    assert block_set.total_blocks > 0
    for block_type in block_set.types:
        assert block_type.label in block_type.key
    assert not recwarn.list


def test_giraffe_counts_and_masses():
    giraffe = load_blockset("giraffe")
    counts = {t.label: t.count for t in giraffe.types}
    assert counts == {"25x25x25-cuboid": 6, "25x25x50-cuboid": 5, "90x70x20-cuboid": 1}
    slab = next(t for t in giraffe.types if t.label == "90x70x20-cuboid")
    assert slab.mass_kg == pytest.approx(0.126)


def test_shark_uses_true_dimensions_and_conftable_its_real_top():
    shark = {t.label for t in load_blockset("shark").types}
    assert "25x25x50-cuboid" in shark
    conftable = {t.label for t in load_blockset("conftable").types}
    assert "100x60x10-cuboid" in conftable


def test_cylinder_label_uses_diameter():
    burger = load_blockset("burger")
    bun = next(t for t in burger.types if t.shape is Shape.CYLINDER and t.height_mm == 10)
    assert bun.label == "60x60x10-cylinder"
    assert bun.radius_mm == 30


def write(tmp_path: Path, data) -> Path:
    path = tmp_path / "set.json"
    path.write_text(json.dumps(data) if not isinstance(data, str) else data)
    return path


@pytest.mark.parametrize(
    ("entry", "fragment"),
    [
        (
            {"dimensions": {"x": 0, "y": 1, "z": 1}, "shape": "cuboid", "number_available": 1},
            "dimensions.x",
        ),
        ({"dimensions": {"x": 1, "y": 1, "z": 1}, "shape": "cone", "number_available": 1}, "shape"),
        (
            {"dimensions": {"x": 1, "y": 1, "z": 1}, "shape": "cuboid", "number_available": -1},
            "number_available",
        ),
        (
            {"dimensions": {"radius": 1}, "shape": "cylinder", "number_available": 1},
            "dimensions.height",
        ),
    ],
)
def test_malformed_block_set_names_the_type_and_field(tmp_path, entry, fragment):
    path = write(tmp_path, {"bad-type": entry})
    with pytest.raises(BlockSetError) as err:
        load_blockset(path)
    assert "bad-type" in str(err.value) and fragment in str(err.value)
    assert str(path) in str(err.value)


def test_key_that_disagrees_warns_but_loads(tmp_path):
    path = write(
        tmp_path,
        {
            "large-120x60x10-cuboid": {
                "dimensions": {"x": 100, "y": 60, "z": 10},
                "shape": "cuboid",
                "number_available": 1,
            }
        },
    )
    with pytest.warns(UserWarning, match="100x60x10"):
        block_set = load_blockset(path)
    assert block_set.types[0].extents_mm == (100, 60, 10)


def test_not_json_is_a_block_set_error(tmp_path):
    with pytest.raises(BlockSetError, match="not valid JSON"):
        load_blockset(write(tmp_path, "{nope"))


def test_unknown_name_lists_bundled_sets():
    with pytest.raises(BlockSetError, match="giraffe"):
        load_blockset("no-such-set")


def test_a_block_type_below_1_mm_is_refused_and_1_mm_is_kept(tmp_path):
    entry = {"dimensions": {"x": 1, "y": 0.5, "z": 1}, "shape": "cuboid", "number_available": 1}
    path = write(tmp_path, {"thin": entry})
    with pytest.raises(BlockSetError) as err:
        load_blockset(path)
    assert str(err.value) == (
        f"{path}: block type 'thin': field 'dimensions.y': must be at least 1 mm and at most "
        "1000 mm, got 0.5"
    )
    entry["dimensions"]["y"] = 1
    assert load_blockset(write(tmp_path, {"thin": entry})).types[0].extents_mm == (1.0, 1.0, 1.0)
