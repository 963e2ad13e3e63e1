"""Jacobians, the camera's projection and the head's reach over the workspace."""

from __future__ import annotations

import math

import numpy as np

from body import model as M
from body.kinematics import Kinematics


def test_hand_jacobian_matches_finite_differences(kin):
    rng = np.random.default_rng(3)
    for _ in range(20):
        q = rng.uniform(kin.lower * 0.8, kin.upper * 0.8)
        p, R, J = kin.hand_state(q)
        eps = 1e-7
        for c, i in enumerate(kin.arm_index):
            dq = q.copy()
            dq[i] += eps
            p2, R2 = kin.hand_pose(dq)
            np.testing.assert_allclose((p2 - p) / eps, J[:3, c], atol=1e-5)
            # angular part: (R2 R^T - I) / eps ~ skew(omega)
            W = (R2 @ R.T - np.eye(3)) / eps
            np.testing.assert_allclose([W[2, 1], W[0, 2], W[1, 0]], J[3:, c], atol=1e-5)


def test_known_points_project_to_the_pixels_K_predicts(kin):
    K = kin.intrinsics.K
    rng = np.random.default_rng(11)
    for _ in range(20):
        q = kin.full_q(rng.uniform([-0.5, 0.3], [0.5, 1.2]), np.zeros(7))
        T = kin.camera_pose(q)
        for _ in range(10):
            # A point in front of the camera, built in the optical frame and moved to the world.
            pc = np.array([rng.uniform(-0.3, 0.3), rng.uniform(-0.2, 0.2), rng.uniform(0.5, 1.5)])
            pw = T[:3, :3] @ pc + T[:3, 3]
            x = K @ pc
            expected = x[:2] / x[2]
            assert np.abs(kin.project(pw, q) - expected).max() < 0.5
            assert np.abs(kin.project(pw, q) - expected).max() < 1e-9


def test_field_of_view_edges(kin):
    intr = kin.intrinsics
    assert abs(math.degrees(intr.horizontal_fov) - 60.0) < 1e-9
    q = kin.full_q([0.2, 0.7], np.zeros(7))
    T = kin.camera_pose(q)
    half = math.radians(30.0)
    on_axis = T[:3, 3] + 2.0 * T[:3, 2]
    right_edge = T[:3, 3] + T[:3, :3] @ np.array([math.tan(half), 0.0, 1.0])
    np.testing.assert_allclose(kin.project(on_axis, q), [159.5, 119.5], atol=1e-9)
    # The ray at half the field of view to the right meets the outer edge of the last pixel column.
    np.testing.assert_allclose(kin.project(right_edge, q), [319.5, 119.5], atol=1e-9)


def test_optical_frame_convention(kin):
    # Pan = 0, tilt = 0: the camera looks along base x; image x is base -y (right), image y is base -z (down).
    T = kin.camera_pose(kin.full_q([0.0, 0.0], np.zeros(7)))
    np.testing.assert_allclose(T[:3, 2], [1, 0, 0], atol=1e-10)
    np.testing.assert_allclose(T[:3, 0], [0, -1, 0], atol=1e-10)
    np.testing.assert_allclose(T[:3, 1], [0, 0, -1], atol=1e-10)
    # Positive tilt looks down, positive pan looks left.
    T = kin.camera_pose(kin.full_q([0.3, 0.5], np.zeros(7)))
    assert T[2, 2] < 0 and T[1, 2] > 0


def test_every_workspace_point_can_be_centred(kin):
    lo, hi = kin.lower[kin.head_index], kin.upper[kin.head_index]
    h = np.array([0.0, 0.9])
    for x in np.linspace(*M.WORKSPACE_X, 5):
        for y in np.linspace(*M.WORKSPACE_Y, 7):
            p = np.array([x, y, 0.0])
            h = kin.look_at(p, h)
            assert np.all(h > lo + 0.1) and np.all(h < hi - 0.1), (x, y, h)
            q = kin.full_q(h, np.zeros(7))
            np.testing.assert_allclose(kin.project(p, q), [kin.intrinsics.cx, kin.intrinsics.cy], atol=1e-4)
            np.testing.assert_allclose(kin.gaze_on_table(h, q)[:2], [x, y], atol=1e-6)


def test_frames_stay_consistent_after_a_jacobian_at_another_configuration(kin):
    qa = kin.full_q([0.1, 0.8], np.radians([30, -50, -90, -95, 30, -40, 80]))
    qb = qa + 0.2
    kin.update(qa)
    cam_a = kin.camera_pose().copy()
    kin.hand_state(qb)  # places the joints at qb
    np.testing.assert_allclose(kin.camera_pose(), cam_a, atol=1e-15)
    np.testing.assert_allclose(kin.hand_position(), kin.hand_position(qa.copy()), atol=1e-15)
    fresh = Kinematics(kin.intrinsics)
    np.testing.assert_allclose(kin.hand_position(qa), fresh.hand_position(qa), atol=1e-15)
