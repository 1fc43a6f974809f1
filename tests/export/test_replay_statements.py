"""The replay statement by statement: what each call needs, what it refuses (naming its line),
and how the verdict reads. Small programs, no recorded build: each replay spawns the one
block and runs a few statements."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.errors import SimulationError
from idfra.export import replay
from idfra.export.replay import BlockReplay, ReplayResult, replay_script, verify_script
from idfra.export.script_parser import ScriptError, parse_script
from idfra.plan import parse_plan
from idfra.sim import kinematics
from idfra.sim.layout import SpawnPose
from idfra.sim.world import World
from tests.export.test_replay import ONE_POST, PRINTED, _cuboid

# the guard as idfra writes it (the definitions of an exported program)
GUARD = """\
global guard_target = p[0, 0, 0, 0, 0, 0]
global guard_a = 0.0
global guard_v = 0.0
global guard_done = False
thread guard_move():
  movel(guard_target, a=guard_a, v=guard_v)
  guard_done = True
end
def guarded_movel(target, a, v):
  guard_target = target
  guard_done = False
  mover = run guard_move()
  while not guard_done and tool_contact(direction=get_target_tcp_speed()) == 0:
    sync()
  end
  kill mover
  stopl(3)
end"""


def _program(body: str) -> str:
    """``body`` as the statements of the program's function (its first line is line 2)."""
    lines = "".join(f"  {line}\n" for line in body.splitlines())
    return f"def build():\n{lines}end\nbuild()\n"


def _replay(body: str, **options) -> ReplayResult:
    return replay_script(parse_script(_program(body)), ONE_POST, PRINTED, seed=5, **options)


def _refusal(body: str) -> str:
    with pytest.raises(ScriptError) as caught:
        _replay(body)
    return str(caught.value)


def test_the_verdict_lists_each_block_the_problems_and_the_count_within_tolerance():
    result = ReplayResult(
        [
            BlockReplay(0, "post", "25x25x50-cuboid_1", 1.234, 0.01234, True),
            BlockReplay(1, "", "cube_2", 12.5, 0.2, False),
        ],
        {"movel": 3},
        ["line 7: movel: unreachable"],
    )
    assert not result.success
    assert result.lines() == [
        "block 0 25x25x50-cuboid_1 'post': 1.23 mm, 0.0123 rad ok",
        "block 1 cube_2: 12.50 mm, 0.2000 rad OFF",
        "problem: line 7: movel: unreachable",
        "NOT verified: 1 of 2 blocks within 10 mm and 0.1 rad of the plan",
    ]
    assert result.to_json() == {
        "success": False,
        "tolerance_mm": 10.0,
        "tolerance_rad": 0.1,
        "blocks": [
            {"index": 0, "name": "post", "instance": "25x25x50-cuboid_1", "error_mm": 1.234,
             "orientation_error_rad": 0.01234, "ok": True},
            {"index": 1, "name": "", "instance": "cube_2", "error_mm": 12.5,
             "orientation_error_rad": 0.2, "ok": False},
        ],
        "moves": {"movel": 3},
        "problems": ["line 7: movel: unreachable"],
    }  # fmt: skip


def test_every_block_within_tolerance_is_verified_and_no_block_is_not():
    good = ReplayResult([BlockReplay(0, "a", "cube_1", 0.5, 0.001, True)], {})
    assert good.success
    assert good.lines()[-1] == "verified: 1 of 1 blocks within 10 mm and 0.1 rad of the plan"
    assert good.to_json()["success"] is True
    empty = ReplayResult([], {})
    assert not empty.success
    assert empty.lines() == ["NOT verified: 0 of 0 blocks within 10 mm and 0.1 rad of the plan"]


def test_a_program_that_moves_nothing_leaves_the_block_where_it_spawned():
    result = _replay("set_tcp(p[0, 0, 0.12, 0, 0, 0])\nglobal done = False")
    assert result.moves == {"set_tcp": 1} and result.problems == []
    [block] = result.blocks
    assert (block.index, block.name, block.instance) == (0, "post", "25x25x50-cuboid_1")
    # far from the plan, yet its orientation is within tolerance: the block is off
    assert 150.0 < block.error_mm < 200.0 and block.orientation_error_rad < 0.1
    assert block.error_mm == round(block.error_mm, 3)
    assert block.orientation_error_rad == round(block.orientation_error_rad, 4)
    assert not block.ok and not result.success


def test_the_tool_offset_must_be_the_suction_tip_within_a_tenth_of_a_millimetre():
    assert _replay("set_tcp(p[0, 0, 0.12009, 0, 0, 0])").moves == {"set_tcp": 1}
    expected = "line 2: set_tcp must be the suction tip p[0.0, 0.0, 0.12, 0.0, 0.0, 0.0]"
    assert _refusal("set_tcp(p[0, 0, 0.1202, 0, 0, 0])") == expected
    assert _refusal("set_tcp()") == expected
    assert _refusal("set_tcp([0, 0, 0.12, 0, 0, 0])") == expected


def _world_steps(monkeypatch) -> list[int]:
    """The steps of every ``World.step`` call from now on."""
    steps: list[int] = []
    step = World.step

    def counted(self: World, n: int = 1) -> None:
        steps.append(n)
        step(self, n)

    monkeypatch.setattr(World, "step", counted)
    return steps


def test_a_sleep_steps_the_world_for_its_time_and_is_bounded(monkeypatch):
    steps = _world_steps(monkeypatch)
    assert _replay("sleep(0.5)\nsleep(0)\nsleep(10)").moves == {"sleep": 3}
    start = steps.index(240)  # after the spawn's own settling; 1/480 s a step
    assert steps[start : start + 3] == [240, 0, 4800]
    assert _refusal("sleep(10.5)") == "line 2: sleep(10.5) is not 0..10"
    assert _refusal("sleep(-1)") == "line 2: sleep(-1) is not 0..10"
    assert _refusal("sleep()") == "line 2: sleep: the time must be a number"
    assert _refusal("sleep(True)") == "line 2: sleep: the time must be a number"


def test_the_vacuum_output_grips_or_lets_go_and_other_outputs_are_left_alone():
    result = _replay("set_tool_digital_out(0, True)\nset_tool_digital_out(0, False)")
    assert result.problems == ["line 2: the cup gripped nothing"]
    assert result.moves == {"set_tool_digital_out": 2}
    assert _replay("set_tool_digital_out(1, True)").problems == []
    moved = _replay("set_tool_digital_out(0, True)", suction_output=1)
    assert moved.problems == [] and moved.moves == {"set_tool_digital_out": 1}
    assert _replay("set_tool_digital_out(1, True)", suction_output=1).problems == [
        "line 2: the cup gripped nothing"
    ]
    usage = "line 2: set_tool_digital_out(n, True|False)"
    assert _refusal("set_tool_digital_out(0)") == usage
    assert _refusal("set_tool_digital_out(0, 1)") == usage
    assert _refusal("set_tool_digital_out(0, True, False)") == usage
    assert (
        _refusal("set_tool_digital_out(True, True)")
        == "line 2: set_tool_digital_out: the output must be a number"
    )


def test_a_joint_move_needs_six_numbers():
    assert _refusal("movej()") == "line 2: movej: no target"
    six = "line 2: movej: the target must be six joint angles"
    assert _refusal("movej([0, 0, 0, 0, 0])") == six
    assert _refusal("movej([0, 0, 0, 0, 0, 0, 0])") == six
    assert _refusal("movej(p[0, 0, 0, 0, 0, 0])") == six
    assert (
        _refusal("movej([0, 0, 0, 0, 0, True])") == "line 2: movej: a joint angle must be a number"
    )
    # the angles are read as they come, before the path is tracked
    assert _refusal("movej([0, 0, 0, 0, 0, 0])\nmovej([0, 0, 0, 0, 0])") == six.replace("2", "3")


def test_a_straight_move_needs_a_pose_and_a_positive_speed():
    assert _refusal("movel()") == "line 2: movel: no target pose"
    pose = "line 2: movel: the target must be a pose p[...]"
    assert _refusal("movel([0.1, -0.4, 0.2, 3.14, 0, 0], v=0.25)") == pose
    target = "p[0.1, -0.4, 0.2, 3.14, 0, 0]"
    assert _refusal(f"movel({target})") == "line 2: movel: v must be a number"
    assert _refusal(f"movel({target}, v=True)") == "line 2: movel: v must be a number"
    assert _refusal(f"movel({target}, v=0)") == "line 2: movel: v must be positive"
    assert _refusal(f"movel({target}, v=-0.1)") == "line 2: movel: v must be positive"


def test_a_guarded_move_counts_only_with_a_guard_that_stops_on_contact():
    # the guard is accepted: the call itself is read (and refused for its missing target)
    body = f"{GUARD}\nguarded_movel()"
    assert _refusal(body) == f"line {len(GUARD.splitlines()) + 2}: guarded_movel: no target pose"
    undefined = "the program calls guarded_movel but does not define it"
    assert _refusal("guarded_movel(p[0, 0, 0, 0, 0, 0], a=1, v=0.05)") == undefined
    renamed = GUARD.replace("def guarded_movel(target, a, v)", "def guarded_movel(pose, a, v)")
    assert _refusal(f"{renamed}\nguarded_movel()") == undefined
    no_stop = "guarded_movel does not stop a movel on tool_contact"
    blind = GUARD.replace("tool_contact(direction=get_target_tcp_speed()) == 0", "True")
    assert _refusal(f"{blind}\nguarded_movel()") == no_stop
    still = GUARD.replace("  movel(guard_target, a=guard_a, v=guard_v)\n", "")
    assert _refusal(f"{still}\nguarded_movel()") == no_stop
    # the contact test may sit anywhere in the guard: in a keyword, a list, a nested block
    for contact in (
        "  c = max(0, d=tool_contact())",
        "  c = [0, tool_contact()]",
        "  while True:\n    c = tool_contact()\n  end",
        "  while tool_contact() == 0:\n    sync()\n  end",
    ):
        guard = blind.replace("  kill mover", f"{contact}\n  kill mover")
        lines = len(guard.splitlines()) + 2
        assert (
            _refusal(f"{guard}\nguarded_movel()") == f"line {lines}: guarded_movel: no target pose"
        )


def test_globals_and_blocks_are_set_up_and_anything_else_is_refused():
    setup = "global a = 1.0\nglobal b = False\nglobal c = p[0, 0, 0, 0, 0, 0]\nglobal d = a"
    assert _replay(f"{setup}\nwhile False:\n  sleep(20)\nend").moves == {}
    not_run = "line 2: not a statement the replay runs"
    assert _refusal("x = 1.0") == not_run
    assert _refusal("global x = max(1, 2)") == not_run
    assert _refusal("global x = [1, 2]") == not_run
    assert _refusal("kill mover") == not_run
    assert _refusal("servoj([0, 0, 0, 0, 0, 0])") == (
        "line 2: servoj() is not a motion the replay knows"
    )


def test_the_number_of_statements_is_bounded(monkeypatch):
    monkeypatch.setattr(replay, "MAX_REPLAY_STATEMENTS", 2)
    assert _replay("sleep(0)\nsleep(0)").moves == {"sleep": 2}
    assert _refusal("sleep(0)\nsleep(0)\nsleep(0)") == "3 statements: more than 2"


def test_a_program_file_that_cannot_be_read_or_is_not_utf8_is_refused_naming_it(tmp_path):
    missing = tmp_path / "missing.script"
    with pytest.raises(ScriptError) as caught:
        verify_script(missing, ONE_POST, PRINTED)
    assert str(caught.value) == f"{missing}: cannot read (No such file or directory)"
    latin = tmp_path / "latin.script"
    latin.write_bytes(b"def build():\n  sleep(0) # caf\xe9\nend\nbuild()\n")
    with pytest.raises(ScriptError) as caught:
        verify_script(latin, ONE_POST, PRINTED)
    assert str(caught.value) == f"{latin}: not UTF-8 text (byte 0xe9 at offset 29)"


def test_a_program_file_is_replayed_with_the_options_given(tmp_path):
    path = tmp_path / "still.script"
    path.write_text(_program("sleep(0)"))
    for seed in (0, 5):
        from_file = verify_script(path, ONE_POST, PRINTED, seed=seed)
        direct = (
            _replay("sleep(0)")
            if seed == 5
            else replay_script(parse_script(_program("sleep(0)")), ONE_POST, PRINTED)
        )
        assert from_file.blocks == direct.blocks
    assert verify_script(path, ONE_POST, PRINTED).blocks != _replay("sleep(0)").blocks


def test_a_straight_move_goes_at_the_speed_it_gives(monkeypatch):
    steps = _world_steps(monkeypatch)
    joints = [-1.231046, -1.306184, -1.971238, -1.434971, 1.570797, -2.801842]
    tip = kinematics.forward_tip(np.array(joints))
    x, y, z = tip[:3, 3]
    rx, ry, rz = Rotation.from_matrix(tip[:3, :3]).as_rotvec()
    movej = f"movej([{', '.join(f'{q:.6f}' for q in joints)}], a=1.4, v=1.05, r=0)"
    rise = (
        f"movel(p[{x:.6f}, {y:.6f}, {z + 0.05:.6f}, {rx:.6f}, {ry:.6f}, {rz:.6f}], a=1.2, v=0.025)"
    )
    assert _replay(movej).problems == []
    before = sum(steps)
    steps.clear()
    assert _replay(f"{movej}\n{rise}").problems == []
    # 50 mm at 25 mm/s: 2 s of the world's 1/480 s steps, and little more
    assert 960 <= sum(steps) - before < 1000


def test_a_block_left_where_the_layout_put_it_is_off_by_its_distance_and_turn():
    layout = {"25x25x50-cuboid_1": SpawnPose(0.2, -0.3, 0.12345678)}
    [block] = _replay("sleep(0)", layout=layout).blocks
    # from (0.2, -0.3) to the plan's (0, -0.5): 200 mm along each axis; turned 0.1235 rad
    assert block.error_mm == pytest.approx(282.843, abs=0.005)
    assert block.error_mm == round(block.error_mm, 3) != round(block.error_mm)
    assert block.orientation_error_rad == 0.1235
    assert not block.ok


def test_a_plan_the_set_cannot_build_is_not_replayed():
    plan = parse_plan([_cuboid("big", (33, 33, 33), 0, 0), _cuboid("bigger", (33, 33, 33), 50, 0)],
                      source="big")  # fmt: skip
    with pytest.raises(SimulationError) as caught:
        replay_script(parse_script(_program("sleep(0)")), plan, PRINTED)
    assert str(caught.value) == (
        "the plan needs blocks the set lacks: 33x33x33-cuboid_1, 33x33x33-cuboid_2"
    )
