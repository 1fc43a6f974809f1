"""A build as a robot program: the simulated arm's motions, as a real UR5e would be told them.

The program is the motion plan the simulation executed (the arm's log: every motion's joint
waypoints, every switch of the cup). Each motion becomes one of three moves:

- ``guarded``: the descent just before the cup grips a block, and the lowering of a held
  block onto its support before its last release. It is a straight line that stops on tool
  contact and goes no further than ``guard_overshoot_m`` below the expected contact: the top
  face centre of the block where it lay when the build began (its first pick), the planned
  top face centre (its last release), or where the simulated contact happened (a pick of a
  turned block).
- ``movel``: any other straight vertical motion with the tool's orientation kept (hovers,
  lifts, rises to transit height, retreats), to the pose the simulation reached.
- ``movej``: everything else (transits), joint waypoints no more than ``max_step_rad``
  apart, blended with a radius of at most ``blend_radius_m`` (less where waypoints lie
  closer; 0 at the transit's end, so the move after it starts where planned).
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

import numpy as np

from idfra.config import EXPORT, ExportParams
from idfra.errors import SimulationError
from idfra.sim import kinematics
from idfra.sim.robot import MotionRecord

StepKind = Literal["movej", "movel", "guarded", "suction", "comment"]
VERTICAL_XY_TOL_M = 0.0005  # a motion whose tip strays less than this sideways is vertical
VERTICAL_TURN_TOL_RAD = 0.005  # ... and turns less than this
BLEND_FRACTION = 0.4  # a blend radius is at most this share of its shorter neighbouring segment


@dataclass(frozen=True)
class ProgramStep:
    """One line of the program.

    ``movej``: ``joints`` and the blend radius ``blend_m``; ``movel`` and ``guarded``: the
    tip pose ``tip`` (4x4, base frame) and the tool speed ``speed_m_s``; ``suction``:
    ``on``; ``comment``: ``text``.
    """

    kind: StepKind
    joints: np.ndarray | None = None
    tip: np.ndarray | None = None
    blend_m: float = 0.0
    speed_m_s: float = 0.0
    on: bool = False
    text: str = ""


@dataclass(frozen=True)
class BlockWaypoints:
    """Where the cup is expected to grip and finally release one block (tip poses), and the
    configurations that reach them (on the simulated arm's IK branch)."""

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


def thin(joints: np.ndarray, max_step: float) -> list[np.ndarray]:
    """Waypoints of a motion, kept so consecutive ones differ by at most ``max_step``."""
    kept = [joints[0]]
    for q in joints[1:-1]:
        if np.max(np.abs(q - kept[-1])) >= max_step:
            kept.append(q)
    if len(joints) > 1:
        kept.append(joints[-1])
    return kept


def is_vertical(path: np.ndarray) -> bool:
    """Whether joint waypoints (N, 6) move the tip straight up or down, its orientation kept."""
    tips = kinematics.forward_tip(path)
    sideways = np.linalg.norm(tips[:, :2, 3] - tips[0, :2, 3], axis=1)
    turned = kinematics.rotation_angle(tips[0, :3, :3], tips[:, :3, :3])
    return bool(np.max(sideways) < VERTICAL_XY_TOL_M and np.max(turned) < VERTICAL_TURN_TOL_RAD)


def blend_radii(points: Sequence[np.ndarray], radius_m: float) -> list[float]:
    """A blend radius per waypoint: ``radius_m``, or less where a neighbouring segment is
    short (URScript refuses blends that overlap), and 0 at the last waypoint."""
    tips = kinematics.forward_tip(np.asarray(points))[:, :3, 3]
    lengths = np.linalg.norm(np.diff(tips, axis=0), axis=1)
    radii = []
    for i in range(len(points)):
        if i == len(points) - 1:
            radii.append(0.0)
            continue
        before = lengths[i - 1] if i > 0 else np.inf
        shorter = float(min(before, lengths[i]))
        radii.append(round(min(radius_m, BLEND_FRACTION * shorter), 4))
    return radii


def _switches(log: Sequence[MotionRecord]) -> tuple[dict[int, int], dict[int, int]]:
    """Per body: the log index of its first grip and of its last release."""
    first_on: dict[int, int] = {}
    last_off: dict[int, int] = {}
    for k, record in enumerate(log):
        if record.body is None:
            continue
        if record.suction == "on" and record.body not in first_on:
            first_on[record.body] = k
        if record.suction == "off":
            last_off[record.body] = k
    return first_on, last_off


def _comments(
    log: Sequence[MotionRecord], by_body: dict[int, BlockFaces], first_on: dict[int, int],
    last_off: dict[int, int],
) -> dict[int, str]:  # fmt: skip
    comments = {}
    for k, record in enumerate(log):
        body = record.body
        named = by_body.get(body) if body is not None else None
        if record.suction is None or named is None or body is None:
            continue
        label = f"{named.instance} (plan block {named.index} '{named.name}')"
        if record.suction == "on":
            again = first_on.get(body) != k
            comments[k] = f"pick {label}" + (" again, turned" if again else "")
        else:
            final = last_off.get(body) == k
            comments[k] = f"place {label}" if final else f"set {label} down to turn it"
    return comments


def _ends_in_touch(log: Sequence[MotionRecord], k: int, last_off: dict[int, int]) -> bool:
    """Motion ``k`` is a descent that ends in a touch: the cup's onto a block it then grips,
    or a held block's onto its planned support before its last release. (A block set down
    to be turned is let go in the air, with the cup sideways: that lowering is not guarded.)"""
    if k + 1 >= len(log) or log[k + 1].suction is None:
        return False
    after = log[k + 1]
    return after.suction == "on" or (after.body is not None and last_off.get(after.body) == k + 1)


def guarded_limit(touch: np.ndarray, overshoot_m: float) -> np.ndarray:
    """The limit pose of a guarded descent: ``touch`` (4x4), ``overshoot_m`` lower."""
    limit = touch.copy()
    limit[2, 3] -= overshoot_m
    return limit


def program_from_log(
    log: Sequence[MotionRecord], faces: Sequence[BlockFaces], params: ExportParams = EXPORT
) -> BuildProgram:
    """Turn the arm's log of a build into a program (see the module docstring)."""
    by_body = {f.body: f for f in faces}
    first_on, last_off = _switches(log)
    # where each guarded descent expects its contact: the exact pick and place points
    expected: dict[int, np.ndarray] = {}
    picks: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    places: dict[int, tuple[np.ndarray, np.ndarray]] = {}
    for body, face in by_body.items():
        if body not in first_on or body not in last_off:
            continue
        k_on, k_off = first_on[body], last_off[body]
        picks[body] = _exact(log[k_on].joints[0], face.start_top_m, f"pick {face.instance}")
        places[body] = _exact(log[k_off].joints[0], face.planned_top_m, f"place {face.instance}")
        expected[k_on] = picks[body][1]
        expected[k_off] = places[body][1]
    comments = _comments(log, by_body, first_on, last_off)
    steps: list[ProgramStep] = []
    previous: np.ndarray | None = None  # where the arm is when a motion starts
    for k, record in enumerate(log):
        if record.suction is not None:
            steps.append(ProgramStep("suction", on=record.suction == "on"))
            previous = record.joints[-1]
            continue
        if k + 1 in comments:
            steps.append(ProgramStep("comment", text=comments[k + 1]))
        start = record.joints[:1] if previous is None else previous[None]
        path = np.vstack([start, record.joints])
        end_tip = kinematics.forward_tip(record.joints[-1])
        if _ends_in_touch(log, k, last_off):
            touch = expected.get(k + 1, end_tip)
            limit = guarded_limit(touch, params.guard_overshoot_m)
            steps.append(ProgramStep("guarded", tip=limit, speed_m_s=params.contact_speed_m_s))
        elif is_vertical(path):
            steps.append(ProgramStep("movel", tip=end_tip, speed_m_s=params.linear_speed_m_s))
        else:
            points = thin(record.joints, params.max_step_rad)
            # the first blend also keeps within the segment from where the arm is
            radii = blend_radii([path[0], *points], params.blend_radius_m)[1:]
            steps.extend(
                ProgramStep("movej", joints=q, blend_m=r)
                for q, r in zip(points, radii, strict=True)
            )
        previous = record.joints[-1]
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
