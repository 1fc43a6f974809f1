"""FK of the URDF against our DH model; analytic IK round trips."""

from __future__ import annotations

import numpy as np

from idfra.bullet import BulletClient, pybullet
from idfra.sim import kinematics
from idfra.sim.robot import HOME_SEED, HOME_TIP, down_orientation
from idfra.sim.urdf import ASSET_PATH, urdf_text
from idfra.sim.world import pose_matrix


def _dh_reference(q: np.ndarray) -> np.ndarray:
    """Textbook standard-DH chain, written independently of kinematics.dh_transform."""
    d = [0.1625, 0.0, 0.0, 0.1333, 0.0997, 0.0996]
    a = [0.0, -0.425, -0.3922, 0.0, 0.0, 0.0]
    alpha = [np.pi / 2, 0.0, 0.0, np.pi / 2, -np.pi / 2, 0.0]
    t = np.eye(4)
    for i in range(6):
        rz = np.eye(4)
        rz[:2, :2] = [[np.cos(q[i]), -np.sin(q[i])], [np.sin(q[i]), np.cos(q[i])]]
        tz = np.eye(4)
        tz[2, 3] = d[i]
        tx = np.eye(4)
        tx[0, 3] = a[i]
        rx = np.eye(4)
        rx[1:3, 1:3] = [[np.cos(alpha[i]), -np.sin(alpha[i])], [np.sin(alpha[i]), np.cos(alpha[i])]]
        t = t @ rz @ tz @ tx @ rx
    return t


def test_committed_urdf_is_the_generated_one():
    assert ASSET_PATH.read_text(encoding="utf-8") == urdf_text()


def test_urdf_tool0_matches_dh_model_within_a_millimetre():
    rng = np.random.default_rng(7)
    with BulletClient() as client:
        robot = client.loadURDF(str(ASSET_PATH), useFixedBase=True)
        links = {client.getJointInfo(robot, j)[12].decode(): j for j in range(9)}
        assert {"base_link", "tool0", "suction_tip"} - set(links) == {"base_link"}
        for _ in range(30):
            q = rng.uniform(-np.pi, np.pi, 6)
            for j in range(6):
                client.resetJointState(robot, j, q[j])
            state = client.getLinkState(robot, links["tool0"], computeForwardKinematics=True)
            reference = _dh_reference(q)
            assert np.linalg.norm(np.array(state[4]) - reference[:3, 3]) < 1e-3
            rot = np.asarray(pybullet.getMatrixFromQuaternion(state[5])).reshape(3, 3)
            assert kinematics.rotation_angle(rot, reference[:3, :3]) < np.radians(0.1)
            assert np.allclose(kinematics.forward(q), reference, atol=1e-9)


def test_ik_round_trips_random_configurations():
    rng = np.random.default_rng(3)
    q = rng.uniform(-np.pi, np.pi, (200, 6))
    poses = kinematics.forward_tip(q)
    for pose, start in zip(poses, q, strict=True):
        solution = kinematics.solve_tip(pose, start)
        assert solution is not None
        reached = kinematics.forward_tip(solution)
        assert np.linalg.norm(reached[:3, 3] - pose[:3, 3]) < 1e-3
        assert kinematics.rotation_angle(reached[:3, :3], pose[:3, :3]) < np.radians(1)
        assert np.allclose(solution, start, atol=1e-6)  # the nearest branch is the one we came from


def test_ik_reaches_every_spawn_spot_with_the_cup_down():
    home = kinematics.solve_tip(HOME_TIP, HOME_SEED)
    assert home is not None
    for x in (-0.2, 0.0, 0.2):
        for y in (-0.7, -0.5, -0.3):
            pose = pose_matrix((x, y, 0.01), down_orientation(0.3))
            assert kinematics.solve_tip(pose, home) is not None


def test_ik_reports_an_unreachable_pose():
    pose = pose_matrix((0.0, -1.2, 0.05), down_orientation(0.0))
    assert kinematics.solve_tip(pose, HOME_SEED) is None
