"""Writes ``assets/ur5e.urdf``: a UR5e from its DH table, primitives only, with a suction tool.

Each joint sits where the DH chain puts it (``origin`` = the previous row's
``Tz(d) Tx(a) Rx(alpha)``), so a URDF joint angle is the DH angle, with no offsets. Link
names are the ROS ones (``base_link`` ... ``wrist_3_link``, ``tool0`` = flange); the base frame
is the DH base frame. Masses follow Universal Robots' published link masses; shapes are
cylinders sized like the real arm, with the shoulder and elbow offsets along the joint axes
(upper arm tube outboard by 0.138 m, forearm back by 0.131 m; their sum with the wrist offset
is the DH ``d4``). Regenerate with ``python -m idfra.sim.urdf``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

from idfra.config import (
    SUCTION_CUP_RADIUS_M,
    SUCTION_TOOL_LENGTH_M,
    UR5E_DH_A,
    UR5E_DH_ALPHA,
    UR5E_DH_D,
    UR5E_JOINT_EFFORT_NM,
    UR5E_JOINT_LIMITS_RAD,
    UR5E_JOINT_SPEED_RAD_S,
)

ASSET_PATH = Path(__file__).with_name("assets") / "ur5e.urdf"
JOINT_NAMES = (
    "shoulder_pan_joint",
    "shoulder_lift_joint",
    "elbow_joint",
    "wrist_1_joint",
    "wrist_2_joint",
    "wrist_3_joint",
)
LINK_NAMES = (
    "base_link",
    "shoulder_link",
    "upper_arm_link",
    "forearm_link",
    "wrist_1_link",
    "wrist_2_link",
    "wrist_3_link",
)
# Universal Robots' UR5e link masses (kg), base to wrist 3.
LINK_MASSES_KG = (4.0, 3.761, 8.058, 2.846, 1.37, 1.3, 0.365)
SHOULDER_OFFSET_M = 0.138
ELBOW_OFFSET_M = 0.131
CUP_LENGTH_M = 0.012
ROD_RADIUS_M = 0.012
TOOL_MASS_KG = 0.25

ALONG_X = (0.0, math.pi / 2, 0.0)  # rpy turning a cylinder's z axis onto x
ALONG_Y = (math.pi / 2, 0.0, 0.0)
ALONG_Z = (0.0, 0.0, 0.0)
ARM_RGBA = (0.72, 0.74, 0.76, 1.0)
CAP_RGBA = (0.18, 0.32, 0.52, 1.0)
TOOL_RGBA = (0.15, 0.15, 0.15, 1.0)


@dataclass(frozen=True)
class Cylinder:
    radius: float
    length: float
    xyz: tuple[float, float, float]
    rpy: tuple[float, float, float]
    rgba: tuple[float, float, float, float]


def _f(values: tuple[float, ...]) -> str:
    return " ".join(f"{v:.10g}" for v in values)


def _shape_xml(kind: str, c: Cylinder, material: str) -> str:
    mat = f'<material name="{material}"/>' if kind == "visual" else ""
    return (
        f'    <{kind}><origin xyz="{_f(c.xyz)}" rpy="{_f(c.rpy)}"/>'
        f'<geometry><cylinder radius="{c.radius:.6g}" length="{c.length:.6g}"/></geometry>'
        f"{mat}</{kind}>\n"
    )


def _inertial_xml(mass: float, main: Cylinder | None) -> str:
    if main is None:
        r, h, xyz, rpy = 0.005, 0.005, (0.0, 0.0, 0.0), ALONG_Z
    else:
        r, h, xyz, rpy = main.radius, main.length, main.xyz, main.rpy
    ixx = mass * (3 * r * r + h * h) / 12.0
    izz = mass * r * r / 2.0
    return (
        f'    <inertial><origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/><mass value="{mass:.6g}"/>'
        f'<inertia ixx="{ixx:.6g}" ixy="0" ixz="0" iyy="{ixx:.6g}" iyz="0" izz="{izz:.6g}"/>'
        "</inertial>\n"
    )


def _link_xml(name: str, mass: float, shapes: list[Cylinder]) -> str:
    body = _inertial_xml(mass, shapes[0] if shapes else None)
    for c in shapes:
        material = "cap" if c.rgba == CAP_RGBA else ("tool" if c.rgba == TOOL_RGBA else "arm")
        body += _shape_xml("visual", c, material) + _shape_xml("collision", c, material)
    return f'  <link name="{name}">\n{body}  </link>\n'


def _joint_xml(
    name: str,
    parent: str,
    child: str,
    xyz: tuple[float, float, float],
    rpy: tuple[float, float, float],
    index: int | None,
) -> str:
    origin = f'<origin xyz="{_f(xyz)}" rpy="{_f(rpy)}"/>'
    if index is None:
        return (
            f'  <joint name="{name}" type="fixed"><parent link="{parent}"/>'
            f'<child link="{child}"/>{origin}</joint>\n'
        )
    limit = UR5E_JOINT_LIMITS_RAD[index]
    return (
        f'  <joint name="{name}" type="revolute"><parent link="{parent}"/>'
        f'<child link="{child}"/>{origin}<axis xyz="0 0 1"/>'
        f'<limit lower="{-limit:.6g}" upper="{limit:.6g}" '
        f'effort="{UR5E_JOINT_EFFORT_NM[index]:.6g}" '
        f'velocity="{UR5E_JOINT_SPEED_RAD_S[index]:.6g}"/>'
        '<dynamics damping="0.0" friction="0.0"/></joint>\n'
    )


def _link_shapes() -> list[list[Cylinder]]:
    d1, a2, a3, d4, d5, d6 = (
        UR5E_DH_D[0],
        UR5E_DH_A[1],
        UR5E_DH_A[2],
        UR5E_DH_D[3],
        UR5E_DH_D[4],
        UR5E_DH_D[5],
    )
    so, eo = SHOULDER_OFFSET_M, ELBOW_OFFSET_M
    forearm_z = so - eo
    return [
        # base: the mounting drum
        [Cylinder(0.075, 0.09, (0, 0, 0.045), ALONG_Z, ARM_RGBA)],
        # shoulder: drum up to the shoulder-lift axis (which is this frame's -y at height d1)
        [
            Cylinder(0.06, d1 - 0.09 + 0.02, (0, 0, (0.09 + d1 + 0.02) / 2), ALONG_Z, ARM_RGBA),
            Cylinder(0.06, 0.13, (0, -0.035, d1), ALONG_Y, CAP_RGBA),
        ],
        # upper arm: tube along -x, outboard along the joint axis (+z here)
        [
            Cylinder(0.045, -a2 - 0.09, (a2 / 2, 0, so), ALONG_X, ARM_RGBA),
            Cylinder(0.06, 0.06, (0, 0, so), ALONG_Z, CAP_RGBA),
            Cylinder(0.05, 0.09, (a2, 0, (so + forearm_z) / 2 + 0.02), ALONG_Z, CAP_RGBA),
        ],
        # forearm: tube along -x, back near the shoulder plane
        [
            Cylinder(0.038, -a3 - 0.07, (a3 / 2 + 0.01, 0, forearm_z), ALONG_X, ARM_RGBA),
            Cylinder(0.04, 0.07, (a3, 0, (forearm_z + d4) / 2 - 0.02), ALONG_Z, CAP_RGBA),
        ],
        # wrist 1: the drum on its own axis, where the wrist-2 axis crosses it (height d4)
        [Cylinder(0.038, 0.08, (0, 0, d4), ALONG_Z, CAP_RGBA)],
        # wrist 2: the drum on its own axis, where the wrist-3 axis crosses it (height d5)
        [Cylinder(0.038, 0.08, (0, 0, d5), ALONG_Z, CAP_RGBA)],
        # wrist 3: the flange drum, ending at tool0
        [
            Cylinder(0.032, 0.04, (0, 0, d6 - 0.02), ALONG_Z, ARM_RGBA),
        ],
    ]


def urdf_text() -> str:
    """The URDF, deterministic text (the committed asset must equal it)."""
    shapes = _link_shapes()
    parts = ['<?xml version="1.0"?>\n', "<!-- generated by idfra.sim.urdf; do not edit -->\n"]
    parts.append('<robot name="ur5e_suction">\n')
    for name, rgba in (("arm", ARM_RGBA), ("cap", CAP_RGBA), ("tool", TOOL_RGBA)):
        parts.append(f'  <material name="{name}"><color rgba="{_f(rgba)}"/></material>\n')
    for i, name in enumerate(LINK_NAMES):
        parts.append(_link_xml(name, LINK_MASSES_KG[i], shapes[i]))
    for i, joint in enumerate(JOINT_NAMES):
        if i == 0:
            xyz, rpy = (0.0, 0.0, 0.0), (0.0, 0.0, 0.0)
        else:
            xyz = (UR5E_DH_A[i - 1], 0.0, UR5E_DH_D[i - 1])
            rpy = (UR5E_DH_ALPHA[i - 1], 0.0, 0.0)
        parts.append(_joint_xml(joint, LINK_NAMES[i], LINK_NAMES[i + 1], xyz, rpy, i))
    # flange, suction tool (rod + cup), and the tip frame at the cup's face
    parts.append(_link_xml("tool0", 0.01, []))
    parts.append(
        _joint_xml(
            "wrist_3-tool0",
            "wrist_3_link",
            "tool0",
            (UR5E_DH_A[5], 0.0, UR5E_DH_D[5]),
            (UR5E_DH_ALPHA[5], 0.0, 0.0),
            None,
        )
    )
    rod_length = SUCTION_TOOL_LENGTH_M - CUP_LENGTH_M
    tool_shapes = [
        Cylinder(ROD_RADIUS_M, rod_length, (0, 0, rod_length / 2), ALONG_Z, TOOL_RGBA),
        Cylinder(
            SUCTION_CUP_RADIUS_M,
            CUP_LENGTH_M,
            (0, 0, SUCTION_TOOL_LENGTH_M - CUP_LENGTH_M / 2),
            ALONG_Z,
            TOOL_RGBA,
        ),
    ]
    parts.append(_link_xml("suction_tool", TOOL_MASS_KG, tool_shapes))
    parts.append(
        _joint_xml("tool0-suction_tool", "tool0", "suction_tool", (0, 0, 0), (0, 0, 0), None)
    )
    parts.append(_link_xml("suction_tip", 0.001, []))
    parts.append(
        _joint_xml(
            "suction_tool-suction_tip",
            "suction_tool",
            "suction_tip",
            (0.0, 0.0, SUCTION_TOOL_LENGTH_M),
            (0.0, 0.0, 0.0),
            None,
        )
    )
    parts.append("</robot>\n")
    return "".join(parts)


def write_asset(path: Path = ASSET_PATH) -> Path:
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(urdf_text(), encoding="utf-8")
    return path


if __name__ == "__main__":
    print(write_asset())
