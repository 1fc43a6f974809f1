"""URScript for a UR5e (and the same program as JSON waypoints for a ROS driver).

The program sets the TCP to the suction tip (``set_tcp(p[0, 0, L, 0, 0, 0])``), defines
``guarded_movel`` (a ``movel`` in a thread, killed the moment ``tool_contact`` reports a
touch), then runs the build: blended ``movej`` through transit waypoints (joint angles in
radians, ``r`` in metres), ``movel`` for straight descents and ascents, ``guarded_movel``
for each descent that ends in a touch, ``set_tool_digital_out`` and a ``sleep`` for each
switch of the vacuum, and a comment naming the block before each pick and place. Poses are
``p[x, y, z, rx, ry, rz]`` in the base frame: metres and a rotation vector in radians.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from scipy.spatial.transform import Rotation

from idfra.config import (
    MOTION_LIMITS,
    SUCTION_TOOL_LENGTH_M,
    UR5E_TCP_ACCEL_LIMIT_M_S2,
)
from idfra.errors import InputError
from idfra.export.program import BuildProgram
from idfra.sim.urdf import JOINT_NAMES

PROGRAM_NAME = "build"
GUARDED_MOVE = "guarded_movel"
# stopl's deceleration after a touch (m/s²): from contact speed to rest within a millimetre
GUARD_STOP_ACCEL_M_S2 = 3.0
GUARD_PREAMBLE = f"""\
  global guard_target = p[0, 0, 0, 0, 0, 0]
  global guard_a = 0.0
  global guard_v = 0.0
  global guard_done = False
  thread guard_move():
    movel(guard_target, a=guard_a, v=guard_v)
    guard_done = True
  end
  # a straight move towards target that stops as soon as the tool touches something
  def {GUARDED_MOVE}(target, a, v):
    guard_target = target
    guard_a = a
    guard_v = v
    guard_done = False
    mover = run guard_move()
    while not guard_done and tool_contact(direction=get_target_tcp_speed()) == 0:
      sync()
    end
    kill mover
    stopl({GUARD_STOP_ACCEL_M_S2:g})
  end"""


def check_limits(program: BuildProgram) -> None:
    """Every speed and acceleration the program gives lies within the UR5e's limits.

    Raises:
        InputError: naming the move kind and the value.
    """
    p = program.params
    joint_v, joint_a = min(MOTION_LIMITS.joint_speed_rad_s), min(MOTION_LIMITS.joint_accel_rad_s2)
    checks = (
        ("movej speed", p.joint_speed_rad_s, joint_v, "rad/s"),
        ("movej acceleration", p.joint_accel_rad_s2, joint_a, "rad/s²"),
        ("movel speed", p.linear_speed_m_s, MOTION_LIMITS.tcp_speed_m_s, "m/s"),
        ("guarded movel speed", p.contact_speed_m_s, MOTION_LIMITS.tcp_speed_m_s, "m/s"),
        ("movel acceleration", p.linear_accel_m_s2, UR5E_TCP_ACCEL_LIMIT_M_S2, "m/s²"),
    )
    for what, value, limit, unit in checks:
        if not 0 < value <= limit:
            raise InputError(f"{what} {value:g} {unit} is outside the UR5e's limit ({limit:g})")


def _joints(q: np.ndarray) -> str:
    return "[" + ", ".join(f"{v:.6f}" for v in q) + "]"


def pose_vector(tip: np.ndarray) -> list[float]:
    """A 4x4 pose as URScript's ``p[x, y, z, rx, ry, rz]`` numbers (m, rotation vector rad)."""
    rotvec = Rotation.from_matrix(tip[:3, :3]).as_rotvec()
    return [float(v) for v in (*tip[:3, 3], *rotvec)]


def _pose(tip: np.ndarray) -> str:
    return "p[" + ", ".join(f"{v:.6f}" for v in pose_vector(tip)) + "]"


def urscript(program: BuildProgram) -> str:
    """The program as URScript text."""
    check_limits(program)
    p = program.params
    lines = [
        f"def {PROGRAM_NAME}():",
        f"  set_tcp(p[0, 0, {SUCTION_TOOL_LENGTH_M:.4f}, 0, 0, 0])",
        GUARD_PREAMBLE,
        f"  set_tool_digital_out({p.suction_output}, False)",
    ]
    for step in program.steps:
        if step.kind == "comment":
            lines.append(f"  # {step.text}")
        elif step.kind == "movej":
            assert step.joints is not None
            lines.append(
                f"  movej({_joints(step.joints)}, a={p.joint_accel_rad_s2:g}, "
                f"v={p.joint_speed_rad_s:g}, r={step.blend_m:g})"
            )
        elif step.kind == "movel":
            assert step.tip is not None
            lines.append(
                f"  movel({_pose(step.tip)}, a={p.linear_accel_m_s2:g}, v={step.speed_m_s:g})"
            )
        elif step.kind == "guarded":
            assert step.tip is not None
            lines.append(
                f"  {GUARDED_MOVE}({_pose(step.tip)}, a={p.linear_accel_m_s2:g}, "
                f"v={step.speed_m_s:g})"
            )
        else:
            lines.append(f"  set_tool_digital_out({p.suction_output}, {step.on})")
            lines.append(f"  sleep({p.settle_after_switch_s:g})")
    lines += [f"  set_tool_digital_out({p.suction_output}, False)", "end", f"{PROGRAM_NAME}()", ""]
    return "\n".join(lines)


def _rounded(values: Any) -> list[float]:
    return [round(float(v), 6) for v in values]


def program_json(program: BuildProgram) -> dict[str, Any]:
    """The same program as waypoints: joint names, TCP, moves, switches, and per block the
    pick and place configurations with the tip poses they reach."""
    check_limits(program)
    p = program.params
    steps: list[dict[str, Any]] = []
    for step in program.steps:
        if step.kind == "comment":
            steps.append({"type": "comment", "text": step.text})
        elif step.kind == "movej":
            assert step.joints is not None
            steps.append({"type": "movej", "q": _rounded(step.joints), "r_m": step.blend_m})
        elif step.kind in ("movel", "guarded"):
            assert step.tip is not None
            steps.append(
                {
                    "type": step.kind,
                    "pose": _rounded(pose_vector(step.tip)),
                    "v_m_s": step.speed_m_s,
                }
            )
        else:
            steps.append({"type": "suction", "on": step.on})
    return {
        "joint_names": list(JOINT_NAMES),
        "tcp_m": [0.0, 0.0, SUCTION_TOOL_LENGTH_M, 0.0, 0.0, 0.0],
        "movej": {"a_rad_s2": p.joint_accel_rad_s2, "v_rad_s": p.joint_speed_rad_s},
        "movel": {"a_m_s2": p.linear_accel_m_s2, "v_m_s": p.linear_speed_m_s},
        "guarded": {"v_m_s": p.contact_speed_m_s, "overshoot_m": p.guard_overshoot_m},
        "suction_output": p.suction_output,
        "steps": steps,
        "blocks": [
            {
                "index": b.index,
                "name": b.name,
                "instance": b.instance,
                "pick_q": _rounded(b.pick_joints),
                "place_q": _rounded(b.place_joints),
                "pick_tip_m": _rounded(b.pick_tip[:3, 3]),
                "place_tip_m": _rounded(b.place_tip[:3, 3]),
            }
            for b in program.blocks
        ],
    }
