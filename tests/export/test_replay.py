"""An exported URScript program, parsed and run on the simulated UR5e and cup, builds the plan.

The replay only sees the text: a program that puts a block elsewhere is caught, with that
block's error, and one that leaves the subset is refused naming its line.
"""

from __future__ import annotations

import re

import pytest

from idfra.blocks import load_blockset
from idfra.config import PLACE_TOL_MM
from idfra.export.build import record_build
from idfra.export.replay import replay_script, verify_script
from idfra.export.script_parser import ScriptError, parse_script
from idfra.export.urscript import urscript
from idfra.plan import parse_plan
from tests.export.test_urscript import _plan


def _cuboid(name, dims, x, y, yaw=0.0):
    return {"name": name, "shape": "cuboid", "dimensions": dict(zip("xyz", dims, strict=True)),
            "position": {"x": x, "y": y}, "yaw": yaw}  # fmt: skip


ONE_POST = parse_plan([_cuboid("post", (25, 25, 50), 0, 0)], source="one")
TOWER = parse_plan(
    [_cuboid("post", (25, 25, 50), 0, 0), _cuboid("cap", (25, 25, 25), 0, 0, yaw=30)],
    source="tower",
)
GATE = parse_plan(
    [_cuboid("left", (25, 25, 50), -37.5, 0), _cuboid("right", (25, 25, 50), 37.5, 0),
     _cuboid("lintel", (100, 25, 25), 0, 0)],
    source="gate",
)  # fmt: skip
PRINTED = load_blockset("printed")


@pytest.fixture(scope="module")
def one_post_script():
    program, result = record_build(ONE_POST, PRINTED, seed=5)
    assert result.success
    return urscript(program)


def test_the_replayed_program_puts_the_block_where_planned(one_post_script):
    replayed = replay_script(parse_script(one_post_script), ONE_POST, PRINTED, seed=5)
    assert replayed.success and replayed.problems == []
    [block] = replayed.blocks
    assert (block.index, block.instance, block.ok) == (0, "25x25x50-cuboid_1", True)
    assert block.error_mm < 1.0 and block.orientation_error_rad < 0.01
    assert replayed.moves["guarded_movel"] == 2 and replayed.moves["set_tool_digital_out"] == 4
    assert replayed.moves["sleep"] == 2 and replayed.moves["set_tcp"] == 1
    assert replayed.lines()[-1] == "verified: 1 of 1 blocks within 10 mm and 0.1 rad of the plan"


def test_a_program_that_places_the_block_30_mm_aside_is_caught(one_post_script):
    lines = one_post_script.splitlines()
    place = max(i for i, line in enumerate(lines) if line.strip().startswith("guarded_movel(p["))
    x = float(re.search(r"p\[([-\d.]+),", lines[place]).group(1))  # type: ignore[union-attr]
    lines[place] = lines[place].replace(f"p[{x:.6f},", f"p[{x + 0.03:.6f},", 1)
    replayed = replay_script(parse_script("\n".join(lines)), ONE_POST, PRINTED, seed=5)
    [block] = replayed.blocks
    assert not replayed.success and not block.ok
    assert 20.0 < block.error_mm < 40.0  # the descent went on diagonally to the moved limit
    assert replayed.lines()[-1].startswith("NOT verified: 0 of 1 blocks")
    assert replayed.lines()[0].endswith("OFF")


def test_a_program_that_never_switches_the_vacuum_on_builds_nothing(one_post_script):
    text = one_post_script.replace("set_tool_digital_out(0, True)", "set_tool_digital_out(1, True)")
    replayed = replay_script(parse_script(text), ONE_POST, PRINTED, seed=5)
    assert not replayed.success and replayed.blocks[0].error_mm > PLACE_TOL_MM


def test_a_guarded_move_without_its_definition_is_refused(one_post_script):
    start = one_post_script.index("  def guarded_movel")
    end = one_post_script.index("  end\n", one_post_script.index("kill mover")) + len("  end\n")
    text = one_post_script[:start] + one_post_script[end:]
    with pytest.raises(ScriptError, match="calls guarded_movel but does not define it"):
        replay_script(parse_script(text), ONE_POST, PRINTED, seed=5)


def test_an_unknown_motion_is_refused_naming_its_line(tmp_path):
    text = "def build():\n  servoj([0, 0, 0, 0, 0, 0])\nend\nbuild()\n"
    with pytest.raises(ScriptError, match=r"line 2: servoj\(\) is not a motion the replay knows"):
        replay_script(parse_script(text), ONE_POST, PRINTED, seed=5)
    path = tmp_path / "x.script"
    path.write_bytes(b"def build():\n  movej([1, 2)\nend\nbuild()\n")
    with pytest.raises(ScriptError) as caught:
        verify_script(path, ONE_POST, PRINTED)
    assert str(caught.value) == f"{path}: line 2: expected ',', got ')'"


@pytest.mark.slow
@pytest.mark.parametrize(
    ("plan", "seed", "count"),
    [(TOWER, 2, 2), (GATE, 4, 3), (_plan(), 3, 3)],
    ids=["tower", "gate", "with-a-turn"],
)
def test_an_exported_program_replays_with_every_block_within_tolerance(plan, seed, count, tmp_path):
    program, result = record_build(plan, PRINTED, seed=seed)
    assert result.success
    path = tmp_path / "build.script"
    path.write_text(urscript(program))
    replayed = verify_script(path, plan, PRINTED, seed=seed)
    assert len(replayed.blocks) == count
    assert [b.index for b in replayed.blocks] == list(range(count))
    for block in replayed.blocks:
        assert block.ok and block.error_mm < PLACE_TOL_MM / 5, block
    assert replayed.success and replayed.problems == []
