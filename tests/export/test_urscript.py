"""The exported program against an FK of its own (product of exponentials, not the DH chain
the IK uses), and the shape of the URScript text."""

import re

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.blocks import load_blockset
from idfra.config import MOTION_LIMITS, SUCTION_TOOL_LENGTH_M
from idfra.export.build import record_build
from idfra.export.urscript import program_json, urscript
from idfra.plan import parse_plan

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


def test_script_is_one_build_function_with_named_picks_and_places(program):
    text = urscript(program)
    lines = text.strip().splitlines()
    assert lines[0] == "def build():" and lines[-2:] == ["end", "build()"]
    assert f"set_tcp(p[0, 0, {SUCTION_TOOL_LENGTH_M:.4f}, 0, 0, 0])" in text
    # the lying block is stood down and picked again once turned
    assert text.count("set_tool_digital_out(0, True)") == text.count("# pick ") >= 3
    assert (
        text.count("set_tool_digital_out(0, False)")
        == text.count("# place ") + text.count("# set ") + 2
    )
    for instance in ("25x25x50-cuboid_1", "25x25x25-cuboid_1", "25x25x50-cuboid_2"):
        assert text.count(f"# place {instance}") == 1
        assert f"# pick {instance}" in text
    # the comment comes before the move that grips, which comes before the switch
    pick_line = lines.index(next(line for line in lines if "# pick 25x25x25" in line))
    assert "movej" in lines[pick_line + 1]


def test_waypoints_stay_within_turn_range_and_movej_limits(program):
    text = urscript(program)
    moves = re.findall(r"movej\(\[([^\]]+)\], a=([\d.]+), v=([\d.]+)\)", text)
    assert len(moves) > 20
    for joints, accel, speed in moves:
        q = np.array([float(v) for v in joints.split(",")])
        assert q.shape == (6,) and np.all(np.abs(q) <= 2 * np.pi)
        assert float(speed) <= min(MOTION_LIMITS.joint_speed_rad_s)
        assert float(accel) <= min(MOTION_LIMITS.joint_accel_rad_s2)


def test_json_holds_the_same_waypoints(program):
    data = program_json(program)
    moves = [s for s in data["steps"] if s["type"] == "movej"]
    assert len(moves) == urscript(program).count("movej(")
    assert len(data["joint_names"]) == 6 and data["tcp_m"][2] == SUCTION_TOOL_LENGTH_M
    assert data["blocks"][0]["instance"] == "25x25x50-cuboid_1"
