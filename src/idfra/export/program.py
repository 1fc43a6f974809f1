"""A build as a robot program: the simulated arm's motions, pick and place poses made exact.

The program is the motion plan the simulation executed (the arm's log: every motion's joint
waypoints, every switch of the cup), so a real UR5e moves as the simulated one did. Two
kinds of waypoint are then made exact, since the simulation stops a descent at the moment
of touch, a hair from the ideal: the configuration in which the cup grips a block is put
at the centre of that block's top face as it lay when the build began, and the one in which
it lets go of a block for the last time at the centre of the block's *planned* top face;
each with the orientation the simulated tool had there, on the same IK branch.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from idfra.config import EXPORT, ExportParams
from idfra.errors import SimulationError
from idfra.sim import kinematics
from idfra.sim.robot import MotionRecord


@dataclass(frozen=True)
class ProgramStep:
    """``move`` (to ``joints``), ``suction`` (``on``), or ``comment`` (``text``)."""

    kind: str
    joints: np.ndarray | None = None
    on: bool = False
    text: str = ""


@dataclass(frozen=True)
class BlockWaypoints:
    """Where the cup grips and finally releases one block (joints, and the tip poses)."""

    index: int
    name: str
    instance: str
    pick_joints: np.ndarray
    place_joints: np.ndarray
    pick_tip: np.ndarray  # 4x4 base frame
    place_tip: np.ndarray


@dataclass(frozen=True)
class BuildProgram:
    steps: list[ProgramStep]
    blocks: list[BlockWaypoints]
    params: ExportParams


@dataclass(frozen=True)
class BlockFaces:
    """A block of the build: plan index, names, and the world points the cup goes to."""

    index: int
    name: str
    instance: str
    body: int
    start_top_m: np.ndarray  # (3,) top face centre where it lay before the build
    planned_top_m: np.ndarray  # (3,) planned top face centre


def _exact(q: np.ndarray, point: np.ndarray, what: str) -> tuple[np.ndarray, np.ndarray]:
    """The configuration nearest ``q`` that puts the tip at ``point``, turned as at ``q``."""
    tip = kinematics.forward_tip(q)
    tip[:3, 3] = point
    solved = kinematics.solve_tip(tip, q)
    if solved is None:
        raise SimulationError(f"{what}: no IK solution puts the cup at {np.round(point, 4)}")
    return solved, tip


def _thin(joints: np.ndarray, max_step: float) -> list[np.ndarray]:
    """Waypoints of a motion, kept so consecutive ones differ by at most ``max_step``."""
    kept = [joints[0]]
    for q in joints[1:-1]:
        if np.max(np.abs(q - kept[-1])) >= max_step:
            kept.append(q)
    if len(joints) > 1:
        kept.append(joints[-1])
    return kept


def program_from_log(
    log: Sequence[MotionRecord], faces: Sequence[BlockFaces], params: ExportParams = EXPORT
) -> BuildProgram:
    """Turn the arm's log of a build into a program (see the module docstring)."""
    by_body = {f.body: f for f in faces}
    first_on = {}
    last_off = {}
    for k, record in enumerate(log):
        if record.suction == "on" and record.body not in first_on:
            first_on[record.body] = k
        if record.suction == "off":
            last_off[record.body] = k
    # each exact waypoint replaces the end of the motion just before its switch
    exact: dict[int, np.ndarray] = {}
    picks: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    places: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for body, face in by_body.items():
        if body not in first_on or body not in last_off:
            continue
        k_on, k_off = first_on[body], last_off[body]
        picks[body] = _exact(log[k_on].joints[0], face.start_top_m, f"pick {face.instance}")
        places[body] = _exact(log[k_off].joints[0], face.planned_top_m, f"place {face.instance}")
        exact[k_on] = picks[body][0]
        exact[k_off] = places[body][0]
    comments = {}
    for k, record in enumerate(log):
        named = by_body.get(record.body) if record.body is not None else None
        if record.suction is None or named is None:
            continue
        label = f"{named.instance} (plan block {named.index} '{named.name}')"
        if record.suction == "on":
            again = first_on.get(record.body) != k
            comments[k] = f"pick {label}" + (" again, turned" if again else "")
        else:
            final = last_off.get(record.body) == k
            comments[k] = f"place {label}" if final else f"set {label} down to turn it"
    steps: list[ProgramStep] = []
    for k, record in enumerate(log):
        if record.suction is not None:
            if k in exact:
                steps.append(ProgramStep("move", exact[k]))
            steps.append(ProgramStep("suction", on=record.suction == "on"))
            continue
        points = _thin(record.joints, params.max_step_rad)
        if k + 1 in comments:
            steps.append(ProgramStep("comment", text=comments[k + 1]))
        if k + 1 in exact:
            points = points[:-1]  # the exact waypoint takes the touch point's place
        steps.extend(ProgramStep("move", q) for q in points)
    limits = kinematics.LIMITS
    for step in steps:
        if step.joints is not None and np.any(np.abs(step.joints) > limits + 1e-9):
            raise SimulationError(f"a waypoint leaves the joint limits: {np.round(step.joints, 3)}")
    blocks = [
        BlockWaypoints(
            f.index,
            f.name,
            f.instance,
            picks[f.body][0],
            places[f.body][0],
            picks[f.body][1],
            places[f.body][1],
        )
        for f in faces
        if f.body in picks
    ]
    return BuildProgram(steps, blocks, params)
