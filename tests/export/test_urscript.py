"""The exported program against an FK of its own (product of exponentials, not the DH chain
the IK uses): exact poses, speeds and blend radii, read back from the URScript text."""

import math
from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.blocks import load_blockset
from idfra.config import EXPORT, MOTION_LIMITS, SUCTION_TOOL_LENGTH_M
from idfra.errors import InputError
from idfra.export.build import record_build
from idfra.export.program import BuildProgram, blend_radii, guarded_limit, is_vertical
from idfra.export.script_parser import Call, parse_script
from idfra.export.urscript import GUARDED_MOVE, check_limits, pose_vector, program_json, urscript
from idfra.plan import parse_plan
from idfra.sim.robot import down_orientation
from idfra.sim.world import pose_matrix

# UR5e geometry (Universal Robots' published dimensions, metres)
D1, A2, A3, D4, D5, D6 = 0.1625, -0.425, -0.3922, 0.1333, 0.0997, 0.0996


def _screw_axes() -> list[tuple[np.ndarray, np.ndarray]]:
    """(axis, point on it) of each joint with all joints at zero: the arm stretched along x."""
    y_down = np.array([0.0, -1.0, 0.0])
    return [
        (np.array([0.0, 0.0, 1.0]), np.zeros(3)),
        (y_down, np.array([0.0, 0.0, D1])),
        (y_down, np.array([A2, 0.0, D1])),
        (y_down, np.array([A2 + A3, 0.0, D1])),
        (np.array([0.0, 0.0, -1.0]), np.array([A2 + A3, -D4, D1])),
        (y_down, np.array([A2 + A3, -D4, D1 - D5])),
    ]


HOME_FLANGE = np.array(
    [
        [1.0, 0.0, 0.0, A2 + A3],
        [0.0, 0.0, -1.0, -D4 - D6],
        [0.0, 1.0, 0.0, D1 - D5],
        [0.0, 0.0, 0.0, 1.0],
    ]
)


def poe_flange(q: np.ndarray) -> np.ndarray:
    """Flange pose by the product of exponentials: e^[S1]q1 ... e^[S6]q6 M."""
    out = np.eye(4)
    for (axis, point), angle in zip(_screw_axes(), q, strict=True):
        turn = np.eye(4)
        rotation = Rotation.from_rotvec(axis * angle).as_matrix()
        turn[:3, :3] = rotation
        turn[:3, 3] = (np.eye(3) - rotation) @ point
        out = out @ turn
    return out @ HOME_FLANGE


def _plan():
    blocks = [
        {
            "name": "post",
            "shape": "cuboid",
            "dimensions": {"x": 25, "y": 25, "z": 50},
            "position": {"x": 0, "y": 0},
            "yaw": 0,
        },
        {
            "name": "cap",
            "shape": "cuboid",
            "dimensions": {"x": 25, "y": 25, "z": 25},
            "position": {"x": 0, "y": 0},
            "yaw": 30,
        },
        {
            "name": "lying",
            "shape": "cuboid",
            "dimensions": {"x": 50, "y": 25, "z": 25},
            "position": {"x": 45, "y": 10},
            "yaw": 0,
        },
    ]
    return parse_plan(blocks, source="test")


@pytest.fixture(scope="module")
def program():
    built, result = record_build(_plan(), load_blockset("printed"), seed=3)
    assert result.success
    return built


def test_place_waypoints_put_the_cup_on_the_planned_top_faces(program):
    # planned top face centres in the world (plan origin at (0, -0.5) on the table top)
    planned = {0: (0.0, -0.5, 0.050), 1: (0.0, -0.5, 0.075), 2: (0.045, -0.49, 0.025)}
    tcp = np.eye(4)
    tcp[2, 3] = SUCTION_TOOL_LENGTH_M
    assert sorted(b.index for b in program.blocks) == [0, 1, 2]
    for block in program.blocks:
        tip = poe_flange(block.place_joints) @ tcp
        assert np.linalg.norm(tip[:3, 3] - planned[block.index]) < 0.001
        assert tip[2, 2] == pytest.approx(-1.0, abs=1e-3)  # the cup faces down


def test_pick_waypoints_put_the_cup_on_the_spawned_top_faces(program):
    tcp = np.eye(4)
    tcp[2, 3] = SUCTION_TOOL_LENGTH_M
    for block in program.blocks:
        tip = poe_flange(block.pick_joints) @ tcp
        assert np.linalg.norm(tip[:3, 3] - block.pick_tip[:3, 3]) < 0.001


TCP = np.eye(4)
TCP[2, 3] = SUCTION_TOOL_LENGTH_M
# planned top face centres in the world (plan origin at (0, -0.5) on the table top)
PLANNED_TOPS = {0: (0.0, -0.5, 0.050), 1: (0.0, -0.5, 0.075), 2: (0.045, -0.49, 0.025)}


def _calls(program: BuildProgram) -> list[Call]:
    return [s for s in parse_script(urscript(program)).main.body if isinstance(s, Call)]


def _labelled(program: BuildProgram) -> list[tuple[str, Call]]:
    """Each guarded move with the comment line before the motion that leads to it."""
    lines = urscript(program).splitlines()
    calls = {c.line: c for c in _calls(program)}
    out, label = [], ""
    for number, text in enumerate(lines, start=1):
        if text.strip().startswith("# pick") or text.strip().startswith("# place"):
            label = text.strip()[2:]
        call = calls.get(number)
        if call is not None and call.name == GUARDED_MOVE:
            out.append((label, call))
    return out


def _position(call: Call) -> np.ndarray:
    pose = call.args[0]
    return np.array(pose.values[:3])  # type: ignore[union-attr]


def test_the_script_opens_with_the_tool_and_the_guarded_move_and_ends_with_the_call(program):
    lines = urscript(program).strip().splitlines()
    assert lines[:2] == ["def build():", "  set_tcp(p[0, 0, 0.1200, 0, 0, 0])"]
    assert lines[-3:] == ["  set_tool_digital_out(0, False)", "end", "build()"]
    script = parse_script(urscript(program))
    assert set(script.definitions("def")) == {GUARDED_MOVE}
    assert set(script.definitions("thread")) == {"guard_move"}


def test_every_pick_and_final_place_is_one_guarded_descent_and_a_switch(program):
    calls = _calls(program)
    names = [c.name for c in calls]
    # four grips (the lying block is gripped again once turned), four releases (one set-down)
    assert names.count("set_tool_digital_out") == 4 + 4 + 2
    assert sum(1 for c in calls if c.name == "set_tool_digital_out" and c.args[1] is True) == 4
    assert names.count(GUARDED_MOVE) == 4 + 3  # the set-down to turn is not guarded
    assert names.count("sleep") == 8
    switches = [k for k, c in enumerate(calls) if c.name == "set_tool_digital_out"]
    for k in switches[1:-1]:  # not the vacuum off at the start and at the end
        assert calls[k + 1] == Call("sleep", (0.3,), (), calls[k].line + 1)
    labels = [label for label, _ in _labelled(program)]
    assert labels == [
        "pick 25x25x50-cuboid_1 (plan block 0 'post')",
        "place 25x25x50-cuboid_1 (plan block 0 'post')",
        "pick 25x25x25-cuboid_1 (plan block 1 'cap')",
        "place 25x25x25-cuboid_1 (plan block 1 'cap')",
        "pick 25x25x50-cuboid_2 (plan block 2 'lying')",
        "pick 25x25x50-cuboid_2 (plan block 2 'lying') again, turned",
        "place 25x25x50-cuboid_2 (plan block 2 'lying')",
    ]


def test_a_place_descent_aims_15_mm_below_the_planned_top_face(program):
    places = [(label, call) for label, call in _labelled(program) if label.startswith("place")]
    assert len(places) == 3
    for (_, call), index in zip(places, (0, 1, 2), strict=True):
        x, y, z = PLANNED_TOPS[index]
        assert _position(call) == pytest.approx([x, y, z - 0.015], abs=2e-6)
        assert call.keyword("v") == 0.05 and call.keyword("a") == 1.2


def test_a_first_pick_descent_aims_15_mm_below_the_spawned_top_face(program):
    firsts = {
        label.split()[1]: call
        for label, call in _labelled(program)
        if label.startswith("pick") and not label.endswith("again, turned")
    }
    by_instance = {b.instance: b for b in program.blocks}
    assert sorted(firsts) == sorted(by_instance)
    for instance, call in firsts.items():
        top = by_instance[instance].pick_tip[:3, 3]
        assert _position(call) == pytest.approx(top - [0.0, 0.0, 0.015], abs=2e-6)
        spawned_top = {"25x25x50-cuboid_1": 0.05, "25x25x25-cuboid_1": 0.025,
                       "25x25x50-cuboid_2": 0.05}[instance]  # fmt: skip
        assert top[2] == pytest.approx(spawned_top, abs=1e-3)  # upright in the spawn ring


def test_guarded_and_linear_poses_turn_the_cup_as_the_arm_did(program):
    """Each pose's rotation vector gives the tool orientation of the waypoint it replaces:
    the cup down over a pick or a place."""
    for label, call in _labelled(program):
        pose = call.args[0].values  # type: ignore[union-attr]
        rotation = Rotation.from_rotvec(pose[3:]).as_matrix()
        if not label.endswith("again, turned"):
            assert rotation[:, 2] == pytest.approx([0.0, 0.0, -1.0], abs=2e-3), label


def test_movel_poses_are_where_the_vertical_motions_end(program):
    """movel only for straight vertical motions: its xy is the xy where the arm already is."""
    calls = _calls(program)
    last_xy = None
    movels = 0
    for call in calls:
        if call.name == "movej":
            q = np.array(call.args[0])
            last_xy = (poe_flange(q) @ TCP)[:2, 3]
        elif call.name in ("movel", GUARDED_MOVE):
            xy = _position(call)[:2]
            if call.name == "movel" and last_xy is not None:
                assert xy == pytest.approx(last_xy, abs=1e-3)
                movels += 1
            last_xy = xy
    assert movels >= 10


def test_transit_blend_radii_are_1_cm_or_less_and_0_at_each_transit_end(program):
    calls = _calls(program)
    runs: list[list[Call]] = [[]]
    for call in calls:
        if call.name == "movej":
            runs[-1].append(call)
        elif runs[-1]:
            runs.append([])
    runs = [r for r in runs if r]
    assert len(runs) >= 8
    for run in runs:
        radii = [c.keyword("r") for c in run]
        assert radii[-1] == 0.0
        tips = np.array([(poe_flange(np.array(c.args[0])) @ TCP)[:3, 3] for c in run])
        lengths = np.linalg.norm(np.diff(tips, axis=0), axis=1)
        for i, r in enumerate(radii[:-1]):
            if i == 0:  # its segment from where the arm was bounds it too
                assert 0 <= r <= round(min(0.01, 0.4 * lengths[0]), 4) + 1e-4
                continue
            shorter = min(lengths[i], lengths[i - 1])
            assert r == pytest.approx(round(min(0.01, 0.4 * shorter), 4), abs=2e-4)
    assert sum(c.keyword("r") == 0.01 for c in calls if c.name == "movej") > 20


def test_speeds_and_accelerations_are_the_parameters_within_the_ur5e_limits(program):
    expected = {"movej": {"a": 1.4, "v": 1.05}, "movel": {"a": 1.2, "v": 0.25},
                GUARDED_MOVE: {"a": 1.2, "v": 0.05}}  # fmt: skip
    for call in _calls(program):
        if call.name in expected:
            assert {k: call.keyword(k) for k in ("a", "v")} == expected[call.name], call
            q = call.args[0]
            if call.name == "movej":
                assert len(q) == 6 and all(abs(v) <= 2 * np.pi for v in q)  # type: ignore[arg-type]
    assert min(MOTION_LIMITS.joint_speed_rad_s) >= 1.05 and MOTION_LIMITS.tcp_speed_m_s >= 0.25


@pytest.mark.parametrize(
    ("field", "value", "message"),
    [
        ("linear_speed_m_s", 0.51, "movel speed 0.51 m/s is outside the UR5e's limit (0.5)"),
        ("contact_speed_m_s", 0.6, "guarded movel speed 0.6 m/s is outside the UR5e's limit (0.5)"),
        ("linear_accel_m_s2", 2.5, "movel acceleration 2.5 m/s² is outside the UR5e's limit (2.4)"),
        ("joint_speed_rad_s", 3.2, "movej speed 3.2 rad/s is outside the UR5e's limit (3.14)"),
        (
            "joint_accel_rad_s2",
            5.5,
            "movej acceleration 5.5 rad/s² is outside the UR5e's limit (5)",
        ),
    ],
)
def test_a_speed_beyond_the_limits_is_refused(field, value, message):
    program = BuildProgram([], [], replace(EXPORT, **{field: value}))
    with pytest.raises(InputError) as caught:
        check_limits(program)
    assert str(caught.value) == message


def test_the_limits_themselves_are_accepted():
    at_limits = replace(
        EXPORT, linear_speed_m_s=0.5, contact_speed_m_s=0.5, linear_accel_m_s2=2.4,
        joint_speed_rad_s=3.14, joint_accel_rad_s2=5.0,
    )  # fmt: skip
    check_limits(BuildProgram([], [], at_limits))


def test_a_pose_is_metres_and_a_rotation_vector_in_radians():
    down = pose_matrix([0.1, -0.25, 0.3], down_orientation(0.0))
    assert pose_vector(down) == pytest.approx([0.1, -0.25, 0.3, math.pi, 0.0, 0.0])
    turned = pose_matrix([0.0, 0.0, 0.0], Rotation.from_euler("z", 90, degrees=True).as_matrix())
    assert pose_vector(turned) == pytest.approx([0.0, 0.0, 0.0, 0.0, 0.0, math.pi / 2])


def test_the_guarded_limit_lies_the_overshoot_below_the_touch():
    touch = pose_matrix([0.1, -0.5, 0.05], down_orientation(0.3))
    limit = guarded_limit(touch, 0.015)
    assert limit[:3, 3] == pytest.approx([0.1, -0.5, 0.035])
    assert np.array_equal(limit[:3, :3], touch[:3, :3]) and touch[2, 3] == 0.05


def test_blend_radii_shrink_beside_short_segments_and_end_at_0():
    from idfra.sim import kinematics
    from idfra.sim.robot import HOME_SEED

    q = [HOME_SEED + np.array([d, 0, 0, 0, 0, 0]) for d in (0.0, 0.1, 0.101, 0.3)]
    tips = kinematics.forward_tip(np.array(q))[:, :3, 3]
    short = float(np.linalg.norm(tips[2] - tips[1]))
    assert blend_radii(q, 0.01) == [0.01, round(0.4 * short, 4), round(0.4 * short, 4), 0.0]
    assert 0 < round(0.4 * short, 4) < 0.01
    assert blend_radii(q[:1], 0.01) == [0.0]


def test_only_a_straight_vertical_motion_counts_as_vertical():
    from idfra.sim import kinematics
    from idfra.sim.robot import HOME_SEED

    start = kinematics.forward_tip(HOME_SEED)
    down = start.copy()
    down[2, 3] -= 0.05
    aside = start.copy()
    aside[0, 3] += 0.01
    q_down = kinematics.solve_tip(down, HOME_SEED)
    q_aside = kinematics.solve_tip(aside, HOME_SEED)
    assert q_down is not None and q_aside is not None
    assert is_vertical(np.array([HOME_SEED, q_down])) is True
    assert is_vertical(np.array([HOME_SEED, q_aside])) is False
    assert is_vertical(np.array([HOME_SEED, HOME_SEED + np.array([0, 0, 0, 0, 0, 0.05])])) is False


def test_json_holds_the_same_moves(program):
    data = program_json(program)
    calls = _calls(program)
    for kind, name in (("movej", "movej"), ("movel", "movel"), ("guarded", GUARDED_MOVE)):
        assert sum(s["type"] == kind for s in data["steps"]) == sum(c.name == name for c in calls)
    moves = [s for s in data["steps"] if s["type"] == "movej"]
    joints = [c.args[0] for c in calls if c.name == "movej"]
    assert np.allclose([m["q"] for m in moves], joints, atol=1e-6, rtol=0)
    assert len(data["joint_names"]) == 6 and data["tcp_m"][2] == SUCTION_TOOL_LENGTH_M
    assert data["blocks"][0]["instance"] == "25x25x50-cuboid_1"
    assert data["guarded"] == {"v_m_s": 0.05, "overshoot_m": 0.015}
