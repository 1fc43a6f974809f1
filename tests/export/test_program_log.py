"""A program from a hand-made log of the arm (no simulation): which motion becomes which
move, where each guarded descent aims, the comments before picks and places, the thinned and
blended transits, and the refusals."""

from __future__ import annotations

from dataclasses import replace

import numpy as np
import pytest

from idfra.config import EXPORT
from idfra.errors import SimulationError
from idfra.export.program import BlockFaces, is_vertical, program_from_log, thin
from idfra.sim import kinematics
from idfra.sim.robot import HOME_SEED, MotionRecord, down_orientation
from idfra.sim.world import pose_matrix

BODY, OTHER = 7, 8
HOVER_Z, TOUCH_Z = 0.10, 0.03


def down_at(x: float, y: float, z: float, near: np.ndarray, yaw: float = 0.0) -> np.ndarray:
    q = kinematics.solve_tip(pose_matrix([x, y, z], down_orientation(yaw)), near)
    assert q is not None
    return q


def vertical(q_from: np.ndarray, z_to: float, points: int = 4) -> np.ndarray:
    """Joint waypoints moving the tip straight from where ``q_from`` puts it to ``z_to``."""
    start = kinematics.forward_tip(q_from)
    path = [q_from]
    for z in np.linspace(start[2, 3], z_to, points)[1:]:
        tip = start.copy()
        tip[2, 3] = z
        q = kinematics.solve_tip(tip, path[-1])
        assert q is not None
        path.append(q)
    return np.array(path)


def motion(joints: np.ndarray) -> MotionRecord:
    return MotionRecord(np.asarray(joints))


def switch(q: np.ndarray, on: bool, body: int = BODY) -> MotionRecord:
    return MotionRecord(q[None], "on" if on else "off", body)


def turn_base(q: np.ndarray, steps: int) -> np.ndarray:
    """A transit turning only the base, 0.1 rad a waypoint."""
    return np.array([q + np.array([0.1 * k, 0, 0, 0, 0, 0]) for k in range(steps + 1)])


@pytest.fixture(scope="module")
def pick_and_place():
    hover_a = down_at(0.1, -0.45, HOVER_Z, HOME_SEED)
    descent_a = vertical(hover_a, TOUCH_Z)
    transit = turn_base(hover_a, 4)
    hover_b = transit[-1]
    descent_b = vertical(hover_b, 0.06)
    log = [
        motion(np.array([HOME_SEED, hover_a])),  # 0: from home, sideways
        motion(descent_a),  # 1: down onto the block
        switch(descent_a[-1], True),  # 2
        motion(descent_a[::-1]),  # 3: lift
        motion(transit),  # 4
        motion(descent_b),  # 5: lower it onto its support
        switch(descent_b[-1], False),  # 6
        motion(descent_b[::-1]),  # 7: rise
    ]
    touch_a = kinematics.forward_tip(descent_a[-1])
    touch_b = kinematics.forward_tip(descent_b[-1])
    faces = [
        BlockFaces(0, "post", "a", BODY, touch_a[:3, 3], touch_b[:3, 3] + [0, 0, -0.002]),
        BlockFaces(1, "cap", "b", OTHER, touch_a[:3, 3], touch_b[:3, 3]),  # never gripped
    ]
    return log, faces, touch_a, touch_b


def test_each_motion_becomes_the_move_it_is(pick_and_place):
    log, faces, _, _ = pick_and_place
    program = program_from_log(log, faces)
    kinds = [s.kind if s.kind != "comment" else s.text for s in program.steps]
    assert kinds == [
        "movej", "movej",  # home -> hover: its two waypoints
        "pick a (plan block 0 'post')", "guarded", "suction", "movel",
        "movej", "movej", "movej",  # the base turn, thinned to every 0.2 rad
        "place a (plan block 0 'post')", "guarded", "suction", "movel",
    ]  # fmt: skip
    assert [s.on for s in program.steps if s.kind == "suction"] == [True, False]
    assert program.params is EXPORT


def test_guarded_descents_aim_the_overshoot_below_the_expected_faces(pick_and_place):
    log, faces, touch_a, touch_b = pick_and_place
    params = replace(EXPORT, guard_overshoot_m=0.02, contact_speed_m_s=0.04)
    program = program_from_log(log, faces, params)
    pick, place = [s for s in program.steps if s.kind == "guarded"]
    assert pick.speed_m_s == place.speed_m_s == 0.04
    assert pick.tip is not None and place.tip is not None
    assert pick.tip[:3, 3] == pytest.approx(touch_a[:3, 3] - [0, 0, 0.02], abs=1e-9)
    assert place.tip[:3, 3] == pytest.approx(touch_b[:3, 3] - [0, 0, 0.022], abs=1e-9)
    assert np.allclose(pick.tip[:3, :3], touch_a[:3, :3], atol=1e-9)
    (block,) = program.blocks
    assert (block.index, block.name, block.instance) == (0, "post", "a")
    assert block.pick_tip[:3, 3] == pytest.approx(touch_a[:3, 3], abs=1e-9)
    assert block.place_tip[:3, 3] == pytest.approx(touch_b[:3, 3] - [0, 0, 0.002], abs=1e-9)
    assert kinematics.forward_tip(block.pick_joints)[:3, 3] == pytest.approx(
        touch_a[:3, 3], abs=1e-6
    )
    assert kinematics.forward_tip(block.place_joints)[:3, 3] == pytest.approx(
        block.place_tip[:3, 3], abs=1e-6
    )
    assert np.max(np.abs(block.pick_joints - log[2].joints[0])) < 0.01  # the same IK branch


def test_straight_moves_end_where_the_motion_did_at_the_linear_speed(pick_and_place):
    log, faces, _, _ = pick_and_place
    program = program_from_log(log, faces, replace(EXPORT, linear_speed_m_s=0.2))
    lift, rise = [s for s in program.steps if s.kind == "movel"]
    assert lift.speed_m_s == rise.speed_m_s == 0.2
    assert lift.tip is not None and rise.tip is not None
    assert np.allclose(lift.tip, kinematics.forward_tip(log[3].joints[-1]), atol=1e-12)
    assert np.allclose(rise.tip, kinematics.forward_tip(log[7].joints[-1]), atol=1e-12)


def test_transit_waypoints_are_thinned_and_blended_to_0_at_either_end(pick_and_place):
    log, faces, _, _ = pick_and_place
    program = program_from_log(log, faces, replace(EXPORT, blend_radius_m=0.02))
    moves = [s for s in program.steps if s.kind == "movej"]
    turn = moves[2:]
    transit = log[4].joints
    assert np.array_equal(np.array([m.joints for m in turn]), transit[[0, 2, 4]])
    # the first waypoint is where the arm already is: nothing to blend with
    assert [m.blend_m for m in turn] == [0.0, 0.02, 0.0]
    assert [m.blend_m for m in moves[:2]] == [0.0, 0.0]


def test_a_shorter_step_keeps_more_waypoints(pick_and_place):
    log, faces, _, _ = pick_and_place
    program = program_from_log(log, faces, replace(EXPORT, max_step_rad=0.09))
    assert sum(s.kind == "movej" for s in program.steps) == 2 + 5


def test_thinning_keeps_the_ends_and_each_waypoint_a_step_from_the_last_kept():
    joints = np.array([[0.0] * 6, [0.1] + [0.0] * 5, [0.15] + [0.0] * 5, [0.2] + [0.0] * 5,
                       [0.29] + [0.0] * 5, [0.3] + [0.0] * 5])  # fmt: skip
    kept = thin(joints, 0.15)
    assert [float(q[0]) for q in kept] == [0.0, 0.15, 0.3]
    assert [float(q[0]) for q in thin(joints[:1], 0.15)] == [0.0]
    assert [float(q[0]) for q in thin(joints[:2], 0.15)] == [0.0, 0.1]


def test_a_block_set_down_to_be_turned_is_picked_again_and_only_touches_are_guarded(
    pick_and_place,
):
    log, faces, _, _ = pick_and_place
    hover_c = down_at(0.0, -0.5, HOVER_Z, log[3].joints[-1])
    down_c = vertical(hover_c, 0.05)
    turned = down_at(0.0, -0.5, 0.05, down_c[-1], yaw=0.5)
    turned_log = [
        *log[:4],
        motion(np.array([log[3].joints[-1], hover_c])),  # 4
        motion(down_c),  # 5: lowered, let go in the air
        switch(down_c[-1], False),  # 6
        motion(np.array([down_c[-1], turned])),  # 7: the cup turns
        switch(turned, True),  # 8: gripped again where it lies
        *log[4:],  # 9...: on to its place
    ]
    program = program_from_log(turned_log, faces)
    texts = [s.text for s in program.steps if s.kind == "comment"]
    assert texts == [
        "pick a (plan block 0 'post')",
        "set a (plan block 0 'post') down to turn it",
        "pick a (plan block 0 'post') again, turned",
        "place a (plan block 0 'post')",
    ]
    kinds = [s.kind for s in program.steps]
    set_down = kinds.index("comment", kinds.index("comment") + 1)
    assert kinds[set_down + 1] == "movel"  # lowered straight, not guarded
    again = kinds.index("comment", set_down + 1)
    regrip = program.steps[again + 1]
    assert regrip.kind == "guarded" and regrip.tip is not None
    expected = kinematics.forward_tip(turned)
    assert regrip.tip[:3, 3] == pytest.approx(expected[:3, 3] - [0, 0, 0.015], abs=1e-9)
    assert sum(k == "guarded" for k in kinds) == 3


def test_a_switch_of_a_body_without_faces_has_no_comment_and_a_guarded_descent(pick_and_place):
    log, faces, _, _ = pick_and_place
    program = program_from_log(log, faces[1:])  # only the block never gripped
    kinds = [s.kind for s in program.steps]
    assert "comment" not in kinds and program.blocks == []
    assert kinds == ["movej", "movej", "guarded", "suction", "movel", "movej", "movej", "movej",
                     "guarded", "suction", "movel"]  # fmt: skip
    # no faces: each descent aims below where the simulated touch happened
    pick, place = [s.tip for s in program.steps if s.kind == "guarded"]
    assert pick is not None and place is not None
    assert pick[:3, 3] == pytest.approx(
        kinematics.forward_tip(log[1].joints[-1])[:3, 3] - [0, 0, 0.015], abs=1e-12
    )
    assert place[:3, 3] == pytest.approx(
        kinematics.forward_tip(log[5].joints[-1])[:3, 3] - [0, 0, 0.015], abs=1e-12
    )


def test_a_face_out_of_reach_is_refused_naming_the_pick(pick_and_place):
    log, faces, _, _ = pick_and_place
    far = replace(faces[0], start_top_m=np.array([3.0, 0.0, 0.0]))
    with pytest.raises(SimulationError, match=r"^pick a: no IK solution puts the cup at \[3"):
        program_from_log(log, [far])
    far = replace(faces[0], planned_top_m=np.array([0.0, 3.0, 0.0]))
    with pytest.raises(SimulationError, match=r"^place a: no IK solution puts the cup at \[0"):
        program_from_log(log, [far])


def test_a_waypoint_past_a_joint_limit_is_refused(pick_and_place):
    log, faces, _, _ = pick_and_place
    beyond = log[0].joints.copy()
    beyond[0, 2] = kinematics.LIMITS[2] + 0.01
    with pytest.raises(SimulationError) as caught:
        program_from_log([motion(beyond), *log[1:]], faces)
    assert str(caught.value) == f"a waypoint leaves the joint limits: {np.round(beyond[0], 3)}"
    at_limit = log[0].joints.copy()
    at_limit[0, 2] = kinematics.LIMITS[2]
    program_from_log([motion(at_limit), *log[1:]], faces)


def test_a_path_drifting_under_the_tolerance_at_every_waypoint_is_vertical():
    start = kinematics.forward_tip(HOME_SEED)
    path = [HOME_SEED]
    for k in range(1, 12):  # each waypoint 0.3 mm aside of the first (the limit is 0.5 mm)
        tip = start.copy()
        tip[0, 3] += 0.0003 if k % 2 else -0.0003
        tip[2, 3] -= 0.005 * k
        q = kinematics.solve_tip(tip, path[-1])
        assert q is not None
        path.append(q)
    assert is_vertical(np.array(path)) is True
    tip = start.copy()
    tip[0, 3] += 0.0006
    aside = kinematics.solve_tip(tip, HOME_SEED)
    assert aside is not None
    assert is_vertical(np.array([*path, aside])) is False


def test_a_path_turning_under_the_tolerance_at_every_waypoint_is_vertical():
    path = [HOME_SEED]
    start = kinematics.forward_tip(HOME_SEED)
    for k in range(1, 6):  # each waypoint 0.003 rad turned from the first (the limit is 0.005)
        yaw = 0.003 if k % 2 else -0.003
        turn = np.array([[np.cos(yaw), -np.sin(yaw), 0], [np.sin(yaw), np.cos(yaw), 0], [0, 0, 1]])
        tip = start.copy()
        tip[:3, :3] = turn @ start[:3, :3]
        tip[2, 3] -= 0.005 * k
        q = kinematics.solve_tip(tip, path[-1])
        assert q is not None
        path.append(q)
    assert is_vertical(np.array(path)) is True


def test_a_log_that_ends_with_the_release_still_guards_the_lowering(pick_and_place):
    log, faces, _, touch_b = pick_and_place
    program = program_from_log(log[:7], faces)
    assert [s.kind for s in program.steps][-2:] == ["guarded", "suction"]
    place = [s for s in program.steps if s.kind == "guarded"][-1]
    assert place.tip is not None
    assert place.tip[:3, 3] == pytest.approx(touch_b[:3, 3] - [0, 0, 0.017], abs=1e-9)


def test_faces_in_any_order_and_a_block_never_released_leave_the_others(pick_and_place):
    log, faces, _, _ = pick_and_place
    reordered = program_from_log(log, faces[::-1])  # the block never gripped comes first
    assert [b.instance for b in reordered.blocks] == ["a"]
    held = program_from_log(log[:4], faces)  # gripped, never let go
    assert held.blocks == [] and [s.kind for s in held.steps].count("comment") == 1


def test_an_unreachable_face_is_named_to_four_places():
    from idfra.export.program import _exact

    with pytest.raises(SimulationError) as caught:
        _exact(HOME_SEED, np.array([3.123456, 0.0, -0.5]), "pick b")
    assert str(caught.value) == "pick b: no IK solution puts the cup at [ 3.1235  0.     -0.5   ]"


def test_the_first_blend_is_bounded_by_its_own_segments_not_the_last_one():
    from idfra.export.program import blend_radii

    q = [HOME_SEED + np.array([d, 0, 0, 0, 0, 0]) for d in (0.0, 0.2, 0.4, 0.4013)]
    tips = kinematics.forward_tip(np.array(q))[:, :3, 3]
    short = float(np.linalg.norm(tips[3] - tips[2]))
    radii = blend_radii(q, 0.01)
    assert radii == [0.01, 0.01, round(0.4 * short, 4), 0.0]
    assert radii[2] != round(0.4 * short, 5)


def test_motions_logged_without_their_start_are_blended_from_where_the_arm_was(pick_and_place):
    log, faces, _, _ = pick_and_place
    without_start = [log[0], *(r if r.suction else motion(r.joints[1:]) for r in log[1:])]
    program = program_from_log(without_start, faces)
    moves = [s for s in program.steps if s.kind == "movej"]
    transit = log[4].joints
    turn = moves[-3:]
    assert np.array_equal(np.array([m.joints for m in turn]), transit[[1, 3, 4]])
    # the first waypoint lies a whole segment from where the lift ended: it is blended too
    assert [m.blend_m for m in turn] == [0.01, 0.01, 0.0]
    assert [s.kind for s in program.steps].count("movel") == 2
