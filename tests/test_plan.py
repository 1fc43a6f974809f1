import pytest

from idfra.errors import PlanError
from idfra.plan import parse_plan, plan_json_schema
from tests.plans import cuboid


def test_rgb_gains_alpha_and_lists_are_accepted():
    plan = parse_plan(
        {
            "target": "x",
            "blocks": [
                {
                    "name": "a",
                    "shape": "Cuboid",
                    "dimensions": [25, 25, 50],
                    "color": [1, 0, 0],
                    "position": [0, 0],
                    "yaw": 10,
                }
            ],
        },
        source="t",
    )
    block = plan.blocks[0]
    assert block.color == (1.0, 0.0, 0.0, 1.0)
    assert block.extents_mm == (25, 25, 50)
    assert block.position.z is None
    assert plan.target == "x"


@pytest.mark.parametrize(
    ("patch", "field"),
    [
        ({"dimensions": {"x": -1, "y": 25, "z": 25}}, "dimensions.x"),
        ({"dimensions": {"x": float("nan"), "y": 25, "z": 25}}, "dimensions.x"),
        ({"position": {"x": float("inf"), "y": 0}}, "position.x"),
        ({"shape": "cone"}, "shape"),
        ({"yaw": float("nan")}, "yaw"),
    ],
)
def test_bad_fields_name_block_index_and_field(patch, field):
    good = cuboid(0, 0, None, (25, 25, 25))
    bad = {**good, **patch}
    with pytest.raises(PlanError) as err:
        parse_plan([good, bad], source="p.json")
    message = str(err.value)
    assert message.startswith("p.json: block 1:")
    assert field in message


def test_a_plan_of_more_blocks_than_the_bound_is_refused_naming_it():
    blocks = [cuboid(30 * (i % 20), 30 * (i // 20), None, (25, 25, 25)) for i in range(201)]
    assert len(parse_plan(blocks[:200], source="p").blocks) == 200
    with pytest.raises(PlanError) as err:
        parse_plan({"blocks": blocks}, source="p.json")
    assert str(err.value) == "p.json: a plan may have at most 200 blocks, got 201"


def test_missing_position_is_reported():
    item = cuboid(0, 0, None, (25, 25, 25))
    del item["position"]
    with pytest.raises(PlanError, match="block 0: field 'position'"):
        parse_plan([item], source="p")


def test_cylinder_needs_radius_and_height():
    with pytest.raises(PlanError, match="radius, height"):
        parse_plan(
            [
                {
                    "shape": "cylinder",
                    "dimensions": {"x": 1, "y": 1, "z": 1},
                    "position": {"x": 0, "y": 0},
                }
            ],
            source="p",
        )


def test_schema_describes_blocks():
    schema = plan_json_schema()
    assert "blocks" in schema["properties"]
    assert "PlacedBlock" in schema["$defs"]


def test_an_alpha_beyond_255_is_refused_even_with_a_0_to_1_colour() -> None:
    block = cuboid(0, 0, None, (25, 25, 25))
    block["color"] = [0.0, 0.0, 0.0, 300.0]
    with pytest.raises(PlanError, match=r"block 0: field 'color': .*0\.\.1"):
        parse_plan([block], source="plan.json")


@pytest.mark.parametrize("tiny", [5e-324, 1e-300, 1e-4, 0.5, 0.999])
def test_a_dimension_below_1_mm_is_refused_naming_the_bound(tiny: float) -> None:
    block = cuboid(0, 0, None, (25, tiny, 25))
    with pytest.raises(PlanError) as err:
        parse_plan([block], source="p.json")
    assert str(err.value) == (
        "p.json: block 0: field 'dimensions.y': a dimension must be at least 1 mm and at most "
        f"1000 mm, got {tiny!r}"
    )


@pytest.mark.parametrize("edge", [1.0, 1000.0])
def test_dimensions_at_the_bounds_are_kept(edge: float) -> None:
    plan = parse_plan([cuboid(0, 0, None, (edge, edge, edge))], source="p")
    assert plan.blocks[0].extents_mm == (edge, edge, edge)
    cylinder = {"shape": "cylinder", "dimensions": {"radius": edge, "height": edge},
                "position": {"x": 0, "y": 0}}  # fmt: skip
    assert parse_plan([cylinder], source="p").blocks[0].dimensions.radius == edge


def test_the_schema_states_the_dimension_bounds() -> None:
    dimensions = plan_json_schema()["$defs"]["Dimensions"]["properties"]
    assert sorted(dimensions) == ["height", "radius", "x", "y", "z"]
    for prop in dimensions.values():
        assert (prop["minimum"], prop["maximum"]) == (1.0, 1000.0)
        assert prop["description"].startswith("millimetres, from 1 ")
