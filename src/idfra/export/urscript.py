"""URScript for a UR5e (and the same program as JSON waypoints for a ROS driver).

The program sets the TCP to the suction tip (``set_tcp(p[0, 0, L, 0, 0, 0])``), moves with
``movej`` through every waypoint (joint angles in radians), switches the vacuum with
``set_tool_digital_out``, names the block before each pick and place, and lives inside
``def build(): ... end`` followed by a call to ``build()``.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from idfra.config import MOTION_LIMITS, SUCTION_TOOL_LENGTH_M
from idfra.errors import InputError
from idfra.export.program import BuildProgram
from idfra.sim.urdf import JOINT_NAMES

PROGRAM_NAME = "build"


def _check_speeds(program: BuildProgram) -> None:
    p = program.params
    if p.joint_speed_rad_s > min(MOTION_LIMITS.joint_speed_rad_s) or p.joint_speed_rad_s <= 0:
        raise InputError(f"movej speed {p.joint_speed_rad_s} rad/s is outside the UR5e's limit")
    if p.joint_accel_rad_s2 > min(MOTION_LIMITS.joint_accel_rad_s2) or p.joint_accel_rad_s2 <= 0:
        raise InputError(f"movej acceleration {p.joint_accel_rad_s2} rad/s² is outside the limit")


def _joints(q: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.6f}" for v in q) + "]"


def urscript(program: BuildProgram) -> str:
    """The program as URScript text."""
    _check_speeds(program)
    p = program.params
    lines = [
        f"def {PROGRAM_NAME}():",
        f"  set_tcp(p[0, 0, {SUCTION_TOOL_LENGTH_M:.4f}, 0, 0, 0])",
        f"  set_tool_digital_out({p.suction_output}, False)",
    ]
    for step in program.steps:
        if step.kind == "comment":
            lines.append(f"  # {step.text}")
        elif step.kind == "move":
            assert step.joints is not None
            lines.append(
                f"  movej({_joints(step.joints)}, a={p.joint_accel_rad_s2:g}, "
                f"v={p.joint_speed_rad_s:g})"
            )
        else:
            lines.append(f"  set_tool_digital_out({p.suction_output}, {step.on})")
            lines.append(f"  sleep({p.settle_after_switch_s:g})")
    lines += [f"  set_tool_digital_out({p.suction_output}, False)", "end", f"{PROGRAM_NAME}()", ""]
    return "\n".join(lines)


def program_json(program: BuildProgram) -> dict[str, Any]:
    """The same program as waypoints: joint names, TCP, moves, switches, and per block the
    pick and place configurations with the tip poses they reach."""
    _check_speeds(program)
    p = program.params
    steps: list[dict[str, Any]] = []
    for step in program.steps:
        if step.kind == "comment":
            steps.append({"type": "comment", "text": step.text})
        elif step.kind == "move":
            assert step.joints is not None
            steps.append({"type": "movej", "q": [round(float(v), 6) for v in step.joints]})
        else:
            steps.append({"type": "suction", "on": step.on})
    return {
        "joint_names": list(JOINT_NAMES),
        "tcp_m": [0.0, 0.0, SUCTION_TOOL_LENGTH_M, 0.0, 0.0, 0.0],
        "movej": {"a_rad_s2": p.joint_accel_rad_s2, "v_rad_s": p.joint_speed_rad_s},
        "suction_output": p.suction_output,
        "steps": steps,
        "blocks": [
            {
                "index": b.index,
                "name": b.name,
                "instance": b.instance,
                "pick_q": [round(float(v), 6) for v in b.pick_joints],
                "place_q": [round(float(v), 6) for v in b.place_joints],
                "pick_tip_m": [round(float(v), 6) for v in b.pick_tip[:3, 3]],
                "place_tip_m": [round(float(v), 6) for v in b.place_tip[:3, 3]],
            }
            for b in program.blocks
        ],
    }
