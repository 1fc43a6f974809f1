"""`idfra check`: the JSON contract, exit codes and one-line errors."""

import json
from pathlib import Path

import pytest

from tests.cli_runner import idfra
from tests.plans import cuboid

EXAMPLE = Path(__file__).resolve().parents[2] / "examples" / "giraffe_plan.json"


def test_check_json_is_one_object_with_the_contract_keys():
    result = idfra("check", str(EXAMPLE), "--blocks", "giraffe", "--json")
    assert result.returncode == 0, result.stderr
    report = json.loads(result.stdout)
    assert set(report) == {
        "ok",
        "schema_ok",
        "stable",
        "stable_in_order",
        "max_displacement_mm",
        "missing_blocks",
        "blocks",
        "equilibrium",
        "unbalanced_blocks",
        "equilibrium_in_order",
        "unreachable",
        "suggested_order",
        "tilt_margin_deg",
        "placement_margin_mm",
        "failing_contacts",
        "failure",
    }
    assert report["unreachable"] == [] and report["suggested_order"] is None
    assert report["ok"] and report["stable"] and report["stable_in_order"]
    assert report["failing_contacts"] == [] and report["failure"] == []
    assert report["tilt_margin_deg"] > 0 and report["placement_margin_mm"] > 0
    assert report["equilibrium"] and report["unbalanced_blocks"] == []
    assert set(report["blocks"][0]) == {
        "index",
        "name",
        "instance",
        "rotation_deg",
        "supports",
        "errors",
        "warnings",
        "displacement_mm",
        "rotation_change_rad",
        "balanced",
        "tilt_margin_deg",
        "placement_margin_mm",
    }
    assert set(report["blocks"][4]["supports"]) == {0, 1, 2, 3}  # the body on four legs


def test_failing_plan_exits_one(tmp_path):
    plan = tmp_path / "p.json"
    plan.write_text(json.dumps([cuboid(0, 0, 40, (25, 25, 25))]))
    result = idfra("check", str(plan), "--blocks", "giraffe", "--json")
    assert result.returncode == 1
    report = json.loads(result.stdout)
    assert "floating" in report["blocks"][0]["errors"] and not report["ok"]


@pytest.mark.parametrize(
    "content",
    [
        "{not json",
        '[{"shape": "cuboid"}]',
        json.dumps([{**cuboid(0, 0, 0, (1, 1, 1)), "shape": "cone"}]),
        json.dumps([cuboid(30 * (i % 15), 30 * (i // 15), None, (25, 25, 25)) for i in range(201)]),
    ],
)
def test_bad_plan_exits_two_with_one_line(tmp_path, content):
    plan = tmp_path / "bad.json"
    plan.write_text(content)
    result = idfra("check", str(plan), "--blocks", "giraffe")
    assert result.returncode == 2
    lines = result.stderr.strip().splitlines()
    assert len(lines) == 1 and "bad.json" in lines[0]
    assert "Traceback" not in result.stderr


def test_bad_block_set_exits_two(tmp_path):
    blocks = tmp_path / "set.json"
    blocks.write_text(
        json.dumps(
            {
                "a": {
                    "dimensions": {"x": 1, "y": 1, "z": 1},
                    "shape": "cuboid",
                    "number_available": -2,
                }
            }
        )
    )
    result = idfra("check", str(EXAMPLE), "--blocks", str(blocks))
    assert result.returncode == 2 and "number_available" in result.stderr


def test_error_text_keeps_brackets(tmp_path):
    plan = tmp_path / "p.json"
    plan.write_text(json.dumps([{**cuboid(0, 0, 12.5, (25, 25, 25)), "color": [1, 2]}]))
    result = idfra("check", str(plan), "--blocks", "giraffe")
    assert result.returncode == 2
    assert "[r, g, b] or [r, g, b, a]" in result.stderr


def test_check_stability_option_chooses_the_judges(tmp_path):
    # a tower that statics balances (0.25 mm inside) and the simulation sees creep over
    tower = [cuboid(4.9 * i, 0, 25 + 50 * i, (25, 25, 50)) for i in range(5)]
    plan = tmp_path / "tower.json"
    plan.write_text(json.dumps(tower))
    verdicts = {}
    for mode in ("sim", "statics", "both"):
        result = idfra("check", str(plan), "--blocks", "printed", "--stability", mode, "--json")
        report = json.loads(result.stdout)
        verdicts[mode] = (result.returncode, report["stable"], report["equilibrium"])
    assert verdicts == {
        "sim": (1, False, None),
        "statics": (0, None, True),
        "both": (1, False, True),
    }


def _staggered_tower(tmp_path: Path, step_mm: float) -> Path:
    plan = tmp_path / "tower.json"
    plan.write_text(json.dumps([cuboid(k * step_mm, 0, None, (25, 25, 25)) for k in range(4)]))
    return plan


def test_check_names_the_joint_that_opens_and_the_blocks_it_carries(tmp_path):
    tower = _staggered_tower(tmp_path, 6.5)
    args = ("check", str(tower), "--blocks", "giraffe", "--stability", "statics")
    result = idfra(*args)
    assert result.returncode == 1
    assert "fails: blocks 1\u20133 tip off block 0 towards +x" in result.stdout
    assert "unbalanced blocks: 1, 2, 3" in result.stdout
    report = json.loads(idfra(*args, "--json").stdout)
    assert [(j["upper"], j["lower"]) for j in report["failing_contacts"]] == [(1, 0)]
    assert report["failing_contacts"][0]["tension_n"] > 0
    assert report["unbalanced_blocks"] == [1, 2, 3]
    assert report["placement_margin_mm"] == 0.0  # the structure up to block 3 does not stand
    assert [b["placement_margin_mm"] for b in report["blocks"]] == [25.6, 6.0, 5.5, 0.0]
    assert report["tilt_margin_deg"] < 0


def test_check_prints_the_margins_of_a_standing_plan(tmp_path):
    tower = _staggered_tower(tmp_path, 3.05)
    result = idfra("check", str(tower), "--blocks", "giraffe", "--stability", "statics")
    assert result.returncode == 0, result.stderr
    assert "least placement margin: 9.4 mm" in result.stdout
    assert "fails:" not in result.stdout


def test_a_plan_judged_whole_only_shows_no_placement_margin_and_no_unit(tmp_path):
    # past MAX_PREFIX_CHECK_BLOCKS (60) there are no prefixes, so no placement margins
    grid = [cuboid(30 * (i % 8) - 105, 30 * (i // 8) - 105, None, (25, 25, 25)) for i in range(61)]
    plan = tmp_path / "grid.json"
    plan.write_text(json.dumps(grid))
    result = idfra("check", str(plan), "--blocks", "giraffe", "--stability", "statics")
    assert "least placement margin: -\n" in result.stdout
