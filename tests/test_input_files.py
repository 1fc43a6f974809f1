"""Plan and block set files that are not what they should be give one clear error each."""

from __future__ import annotations

import codecs
import json
from pathlib import Path

import pytest

from idfra.blocks import load_blockset, parse_blockset
from idfra.check import check_plan
from idfra.errors import BlockSetError, PlanError
from idfra.plan import load_plan, parse_plan
from tests.plans import cuboid

GOOD_PLAN = [cuboid(0, 0, None, (25, 25, 25))]
GOOD_SET = {"cube": {"shape": "cuboid", "dimensions": {"x": 25, "y": 25, "z": 25},
                     "number_available": 2}}  # fmt: skip


def _write(tmp_path: Path, data: bytes) -> Path:
    path = tmp_path / "input.json"
    path.write_bytes(data)
    return path


def _deep(levels: int) -> bytes:
    return b"[" * levels + b"]" * levels


BAD_BYTES = {
    "latin-1": ('[{"name": "caf\xe9"}]'.encode("latin-1"), "not UTF-8 text (byte 0xe9"),
    "utf-16 with BOM": (codecs.BOM_UTF16_LE + json.dumps(GOOD_PLAN).encode("utf-16-le"), "UTF-16"),
    "utf-32 with BOM": (codecs.BOM_UTF32_BE + json.dumps(GOOD_PLAN).encode("utf-32-be"), "UTF-32"),
    "deep nesting": (_deep(50_000), "nested deeper than"),
    "5,000-digit integer": (b'[{"yaw": ' + b"9" * 5000 + b"}]", "5000 digits is too long"),
    "empty": (b"", "not valid JSON"),
}


@pytest.mark.parametrize("case", list(BAD_BYTES))
@pytest.mark.parametrize("loader", [load_plan, load_blockset], ids=["plan", "blockset"])
def test_undecodable_files_are_one_line_errors_naming_the_file(tmp_path, loader, case):
    data, expected = BAD_BYTES[case]
    path = _write(tmp_path, data)
    error = PlanError if loader is load_plan else BlockSetError
    with pytest.raises(error) as caught:
        loader(path)
    message = str(caught.value)
    assert message.startswith(f"{path}: ")
    assert expected in message
    assert "\n" not in message
    assert len(message) < 300


def test_a_utf8_bom_is_accepted(tmp_path):
    path = _write(tmp_path, codecs.BOM_UTF8 + json.dumps(GOOD_PLAN).encode())
    assert len(load_plan(path).blocks) == 1
    path = _write(tmp_path, codecs.BOM_UTF8 + json.dumps(GOOD_SET).encode())
    assert load_blockset(path).types[0].count == 2


def test_brackets_inside_strings_do_not_count_as_nesting(tmp_path):
    plan = [{**GOOD_PLAN[0], "name": "[" * 5000}]
    assert load_plan(_write(tmp_path, json.dumps(plan).encode())).blocks[0].name == "[" * 5000


@pytest.mark.parametrize(
    ("patch", "field"),
    [
        ({"color": [None, 0, 0]}, "color"),
        ({"color": [{}, 0, 0]}, "color"),
        ({"color": [True, 0, 0]}, "color"),
        ({"color": "red"}, "color"),
        ({"dimensions": {"x": True, "y": 25, "z": 25}}, "dimensions.x"),
        ({"dimensions": {"x": 1000.5, "y": 25, "z": 25}}, "dimensions.x"),
        ({"dimensions": {"x": 25, "y": 1e308, "z": 25}}, "dimensions.y"),
        ({"dimensions": {"x": 25, "y": 25, "z": 0}}, "dimensions.z"),
        ({"shape": "cylinder", "dimensions": {"radius": 1e308, "height": 20}}, "dimensions.radius"),
        ({"shape": "cylinder", "dimensions": {"radius": 10, "height": False}}, "dimensions.height"),
        ({"position": {"x": 10_000.5, "y": 0}}, "position.x"),
        ({"position": {"x": 0, "y": -1e308}}, "position.y"),
        ({"position": {"x": 0, "y": 0, "z": 1e308}}, "position.z"),
        ({"position": {"x": True, "y": 0}}, "position.x"),
        ({"yaw": True}, "yaw"),
        ({"yaw": float("inf")}, "yaw"),
        ({"yaw": [1]}, "yaw"),
    ],
)
def test_values_outside_physical_bounds_or_of_the_wrong_type_name_the_field(patch, field):
    with pytest.raises(PlanError) as caught:
        parse_plan([GOOD_PLAN[0], {**GOOD_PLAN[0], **patch}], source="p.json")
    assert str(caught.value).startswith(f"p.json: block 1: field '{field}':")


@pytest.mark.parametrize(
    ("dims", "position"),
    [((1000, 1000, 1000), (0, 0, 500)), ((1.0, 25, 25), (-10_000, 10_000, 10_000))],
)
def test_the_bounds_themselves_are_accepted(dims, position):
    block = cuboid(*position, dims)
    plan = parse_plan([block], source="p")
    assert plan.blocks[0].extents_mm == dims


def test_a_huge_yaw_is_reduced_to_the_same_turn_and_checks_without_crashing():
    plan = parse_plan([cuboid(0, 0, None, (25, 25, 25), yaw=1e308)], source="p")
    assert abs(plan.blocks[0].yaw) < 360.0
    assert parse_plan([cuboid(0, 0, None, (25, 25, 25), yaw=-725)], source="p").blocks[0].yaw == -5
    assert parse_plan([cuboid(0, 0, None, (25, 25, 25), yaw=270)], source="p").blocks[0].yaw == 270
    report = check_plan(plan, parse_blockset(GOOD_SET, name="s", source="s")).report
    assert report.stable is True


def test_a_block_high_in_the_air_is_not_stable():
    plan = parse_plan([cuboid(0, 0, 9_000, (25, 25, 25))], source="p")
    report = check_plan(plan, parse_blockset(GOOD_SET, name="s", source="s")).report
    assert report.stable is False
    assert report.ok is False


def test_a_deeply_nested_block_is_shown_briefly():
    nested: list = []
    for _ in range(10_000):
        nested = [nested]
    with pytest.raises(PlanError) as caught:
        parse_plan([nested], source="p")
    assert len(str(caught.value)) < 120


@pytest.mark.parametrize(
    ("entry", "field"),
    [
        ({"dimensions": {"x": True, "y": 25, "z": 25}}, "dimensions.x"),
        ({"dimensions": {"x": 1001, "y": 25, "z": 25}}, "dimensions.x"),
        ({"dimensions": {"x": 25, "y": 25, "z": 1e308}}, "dimensions.z"),
        ({"shape": "cylinder", "dimensions": {"radius": 2000, "height": 5}}, "dimensions.radius"),
        ({"number_available": 10**300}, "number_available"),
        ({"number_available": -1}, "number_available"),
        ({"number_available": [1]}, "number_available"),
    ],
)
def test_block_set_values_outside_bounds_name_the_field(entry, field):
    bad = {"cube": {**GOOD_SET["cube"], **entry}}
    with pytest.raises(BlockSetError) as caught:
        parse_blockset(bad, name="s", source="s.json")
    message = str(caught.value)
    assert message.startswith("s.json: block type 'cube': field")
    assert f"'{field}'" in message
    assert len(message) < 200
