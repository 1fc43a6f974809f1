"""The URScript text and the JSON of a small hand-made program, line by line (no simulation):
every kind of step, the parameters it takes, and the numbers' formats."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest
from scipy.spatial.transform import Rotation

from idfra.config import EXPORT
from idfra.errors import InputError
from idfra.export.program import BlockWaypoints, BuildProgram, ProgramStep
from idfra.export.urscript import GUARD_PREAMBLE, program_json, urscript
from idfra.sim.robot import down_orientation
from idfra.sim.world import pose_matrix

JOINTS = np.array([0.1, -0.2, 0.3, -0.4, 0.5, -0.6])
PICK_Q = np.array([0.12345678, -1.0, 1.5, -2.0, 0.25, 3.0000004])
DOWN = pose_matrix([0.1, -0.25, 0.3], down_orientation(0.0))
TURNED = pose_matrix([0.05, 0.4, 0.0200004], Rotation.from_euler("z", 90, degrees=True).as_matrix())
PARAMS = replace(EXPORT, suction_output=2, settle_after_switch_s=0.5, linear_accel_m_s2=1.1)


def hand_made() -> BuildProgram:
    steps = [
        ProgramStep("comment", text="pick a (plan block 0 'post')"),
        ProgramStep("movej", joints=JOINTS, blend_m=0.0075),
        ProgramStep("movel", tip=DOWN, speed_m_s=0.25),
        ProgramStep("guarded", tip=TURNED, speed_m_s=0.05),
        ProgramStep("suction", on=True),
        ProgramStep("movej", joints=-JOINTS, blend_m=0.0),
        ProgramStep("suction", on=False),
    ]
    block = BlockWaypoints(0, "post", "a", PICK_Q, -PICK_Q, TURNED, DOWN)
    return BuildProgram(steps, [block], PARAMS)


def test_each_step_is_one_line_of_urscript_with_its_parameters():
    text = urscript(hand_made())
    assert text == "\n".join(
        [
            "def build():",
            "  set_tcp(p[0, 0, 0.1200, 0, 0, 0])",
            GUARD_PREAMBLE,
            "  set_tool_digital_out(2, False)",
            "  # pick a (plan block 0 'post')",
            "  movej([0.100000, -0.200000, 0.300000, -0.400000, 0.500000, -0.600000], "
            "a=1.4, v=1.05, r=0.0075)",
            "  movel(p[0.100000, -0.250000, 0.300000, 3.141593, 0.000000, 0.000000], "
            "a=1.1, v=0.25)",
            "  guarded_movel(p[0.050000, 0.400000, 0.020000, 0.000000, 0.000000, 1.570796], "
            "a=1.1, v=0.05)",
            "  set_tool_digital_out(2, True)",
            "  sleep(0.5)",
            "  movej([-0.100000, 0.200000, -0.300000, 0.400000, -0.500000, 0.600000], "
            "a=1.4, v=1.05, r=0)",
            "  set_tool_digital_out(2, False)",
            "  sleep(0.5)",
            "  set_tool_digital_out(2, False)",
            "end",
            "build()",
            "",
        ]
    )
    assert "  stopl(3)\n  end" in GUARD_PREAMBLE


def test_the_json_holds_each_step_the_parameters_and_the_blocks_waypoints():
    data = program_json(hand_made())
    assert data == {
        "joint_names": [
            "shoulder_pan_joint",
            "shoulder_lift_joint",
            "elbow_joint",
            "wrist_1_joint",
            "wrist_2_joint",
            "wrist_3_joint",
        ],
        "tcp_m": [0.0, 0.0, 0.12, 0.0, 0.0, 0.0],
        "movej": {"a_rad_s2": 1.4, "v_rad_s": 1.05},
        "movel": {"a_m_s2": 1.1, "v_m_s": 0.25},
        "guarded": {"v_m_s": 0.05, "overshoot_m": 0.015},
        "suction_output": 2,
        "steps": [
            {"type": "comment", "text": "pick a (plan block 0 'post')"},
            {"type": "movej", "q": [0.1, -0.2, 0.3, -0.4, 0.5, -0.6], "r_m": 0.0075},
            {"type": "movel", "pose": [0.1, -0.25, 0.3, 3.141593, 0.0, 0.0], "v_m_s": 0.25},
            {"type": "guarded", "pose": [0.05, 0.4, 0.02, 0.0, 0.0, 1.570796], "v_m_s": 0.05},
            {"type": "suction", "on": True},
            {"type": "movej", "q": [-0.1, 0.2, -0.3, 0.4, -0.5, 0.6], "r_m": 0.0},
            {"type": "suction", "on": False},
        ],
        "blocks": [
            {
                "index": 0,
                "name": "post",
                "instance": "a",
                "pick_q": [0.123457, -1.0, 1.5, -2.0, 0.25, 3.0],
                "place_q": [-0.123457, 1.0, -1.5, 2.0, -0.25, -3.0],
                "pick_tip_m": [0.05, 0.4, 0.02],
                "place_tip_m": [0.1, -0.25, 0.3],
            }
        ],
    }


def test_the_text_and_the_json_are_refused_past_a_limit():
    program = BuildProgram([], [], replace(EXPORT, linear_speed_m_s=0.75))
    for write in (urscript, program_json):
        with pytest.raises(InputError, match=r"^movel speed 0.75 m/s is outside the UR5e's"):
            write(program)
