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
