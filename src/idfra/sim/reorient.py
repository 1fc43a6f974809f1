"""Re-orientation: turning a held block onto another face in a free staging spot.

A block that must lie on another face is tilted 90° in the air about a horizontal axis
(the cup turns sideways, towards the robot base), set down in a staging spot, and picked
up again from its new top by the build loop. The staging spot is the first of a grid
(``config.STAGING_GRID``) that the arm can reach with the cup sideways, that leaves room
for the block's turning disc, and whose corridor towards the base lets the wrist through.
"""

from __future__ import annotations

import math

import numpy as np
from shapely.geometry import LineString, Point

from idfra.config import SPAWN, STAGING_GRID, StagingGrid
from idfra.inventory import yaw_matrix
from idfra.rotvec import rotvecs_to_matrices
from idfra.sim.kinematics import lowest_joint_z, solve_tip, solve_tip_high, solve_tip_path
from idfra.sim.primitives import Arm
from idfra.sim.robot import down_orientation
from idfra.sim.symmetry import Z, wrap_angle
from idfra.sim.tasks import BlockTask
from idfra.sim.world import _table_polygon, build_area, pose_matrix

# a staging spot inside the build area keeps this far from every block placed so far
STAGING_STRUCTURE_CLEARANCE_M = 0.04
STAGING_ARM_CLEARANCE_M = 0.015  # the arm turning a block keeps this far from other blocks
# after setting a block down sideways, the cup backs off this far before rising (further,
# at that height, and the wrist sweeps over the blocks between the spot and the base)
STAGING_BACK_OFF_M = 0.025


def staging_spots(
    arm: Arm,
    body: int,
    placed: list[int],
    new_radius: float,
    grid: StagingGrid = STAGING_GRID,
) -> list[np.ndarray]:
    """Free table spots with a free corridor towards the base, nearest first.

    Spots outside the build area come first; then spots inside it that keep
    ``STAGING_STRUCTURE_CLEARANCE_M`` from every block placed so far (the spawn ring is
    often too crowded for a long block's turning disc, and the build area is only
    reserved for the plan's blocks: the staged block is picked up again at once); last,
    spots whose corridor towards the base holds a block, which ``turn`` accepts only if
    the arm keeps its distance from every block there.

    Args:
        placed: the bodies of the blocks placed so far.
        new_radius: the radius of the disc the block sweeps while it turns (m).
    """
    m, world = arm.motion, arm.world
    table, area = _table_polygon(SPAWN), build_area()
    others = [world.footprint(b) for b in world.blocks if b != body]
    structure = [world.footprint(b) for b in placed if b != body]
    here = world.pose(body)[:2, 3]
    outside: list[np.ndarray] = []
    inside: list[np.ndarray] = []
    blocked: list[np.ndarray] = []
    xs = np.arange(grid.x_min_m, grid.x_max_m + grid.step_m / 2, grid.step_m)
    ys = np.arange(grid.y_min_m, grid.y_max_m + grid.step_m / 2, grid.step_m)
    for x in xs:
        for y in ys:
            radius = math.hypot(x, y)
            if not (m.staging_min_reach_m <= radius <= m.staging_max_reach_m):
                continue
            disc = Point(x, y).buffer(new_radius + SPAWN.footprint_gap_m / 2)
            if not table.contains(disc):
                continue
            in_area = disc.intersects(area)
            if in_area and any(disc.distance(o) < STAGING_STRUCTURE_CLEARANCE_M for o in structure):
                continue
            inward = np.array([-x, -y]) / radius
            corridor = LineString(
                [
                    (x, y),
                    (x + inward[0] * m.staging_corridor_m, y + inward[1] * m.staging_corridor_m),
                ]
            ).buffer(m.staging_corridor_half_width_m)
            if any(disc.intersects(o) for o in others):
                continue
            if any(corridor.intersects(o) for o in others):
                blocked.append(np.array([x, y]))
                continue
            (inside if in_area else outside).append(np.array([x, y]))
    for spots in (outside, inside, blocked):
        spots.sort(key=lambda s: float(np.linalg.norm(s - here)))
    return outside + inside + blocked


def turn(
    arm: Arm,
    task: BlockTask,
    body: int,
    axis: np.ndarray,
    placed: list[int],
    grid: StagingGrid = STAGING_GRID,
) -> bool:
    """Lay the held block on the face that puts ``axis`` vertical, in a staging spot.

    Args:
        axis: the block-frame axis that must end vertical.
        placed: the bodies of the blocks placed so far (the structure to keep clear of).
    """
    m, world, robot = arm.motion, arm.world, arm.robot
    spec = world.blocks[body].spec
    extents = np.asarray(spec.extents_m)
    grip = arm.believed_grip()
    assert grip is not None
    pose = world.pose(body)
    rot = pose[:3, :3]
    horizontal = rot @ axis
    horizontal[2] = 0.0
    horizontal /= np.linalg.norm(horizontal)
    new_height = float(np.abs(axis) @ extents)
    new_radius = float(np.linalg.norm(extents)) / 2.0
    angle_h = math.atan2(horizontal[1], horizontal[0])
    bystanders = [b for b in world.blocks if b != body]
    spots = staging_spots(arm, body, placed, new_radius, grid)
    for spot in spots[: grid.max_candidates]:
        n = np.array([-spot[0], -spot[1], 0.0]) / math.hypot(*spot)  # towards the base
        angle_n = math.atan2(n[1], n[0])
        beta = min(
            (wrap_angle(angle_n - angle_h), wrap_angle(angle_n + math.pi - angle_h)), key=abs
        )
        upright = yaw_matrix(math.degrees(beta)) @ rot
        tilted = rotvecs_to_matrices(np.cross(Z, n)[None] * (math.pi / 2))[0] @ upright
        # the cup must stay high enough for the wrist to clear the table
        probe = pose_matrix([spot[0], spot[1], 0.0], tilted) @ np.linalg.inv(grip)
        centre_z = max(new_height / 2 + m.release_gap_m, m.horizontal_tool_min_z_m - probe[2, 3])
        release = pose_matrix([spot[0], spot[1], centre_z], tilted)
        air_z = max(centre_z + new_radius + m.clearance_m, pose[2, 3])
        tip_release = release @ np.linalg.inv(grip)
        q_release = solve_tip_high(tip_release, robot.joint_positions())
        if (
            q_release is None
            or lowest_joint_z(q_release) < tip_release[2, 3] + m.staging_joint_clearance_m
        ):
            continue
        air_tilted = pose_matrix([spot[0], spot[1], air_z], tilted)
        q_air = solve_tip_path(
            (air_tilted @ np.linalg.inv(grip))[None], q_release, max_jump_rad=np.inf
        )
        if not q_air.all_ok:
            continue
        tip_back = tip_release.copy()
        tip_back[:3, 3] -= tip_release[:3, 2] * STAGING_BACK_OFF_M
        q_back = solve_tip_path(tip_back[None], q_release, max_jump_rad=np.inf)
        if not q_back.all_ok:
            continue
        if any(
            robot.clearance(q, bystanders) < STAGING_ARM_CLEARANCE_M
            for q in (q_air.joints[0], q_release, q_back.joints[0])
        ):
            continue
        carry = pose_matrix([spot[0], spot[1], pose[2, 3]], upright)
        carried = arm.line(carry, task.index, "carry to the staging spot", attached=grip)
        if arm.lost_grip(task.index):
            return False
        if not carried.status.ok:
            continue
        air = pose_matrix([spot[0], spot[1], air_z], upright)
        lowered = arm.line(air, task.index, "lower to turning height", attached=grip)
        if arm.lost_grip(task.index):
            return False
        if not lowered.status.ok:
            continue
        # the sideways cup needs the wrist-up branch: change branch in the air
        if not arm.joints(q_air.joints[0], task.index, "tilt the block"):
            return False
        outcome = arm.lower_and_release(release, task.index, body, grip, "set the block down")
        tip = robot.tip_pose()
        back = tip.copy()
        back[:3, 3] -= tip[:3, 2] * STAGING_BACK_OFF_M  # along the cup's axis, off the face
        arm.line(back, task.index, "back off the block", speed=m.approach_speed_m_s * 2)
        up = robot.tip_pose()
        up[2, 3] = max(up[2, 3] + m.clearance_m, arm.transit_tip_z(None))
        arm.line(up, task.index, "rise from the staging spot")
        q_down = solve_tip(pose_matrix(up[:3, 3], down_orientation(0.0)), robot.home)
        if q_down is not None:
            arm.joints(q_down, task.index, "turn the cup down")
        world.settle([body], max_seconds=1.0)
        return outcome.status.ok
    arm.event("reorientation_failed", task.index, "no reachable free staging spot")
    return False
