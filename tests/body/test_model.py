"""The URDF: published LWR 4+ kinematics, aligned joint axes, the frames the rest of the project names."""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin
import pytest

from body import model as M
from body.models import build_urdf

# Published LWR 4+ data, typed here independently of the URDF generator.
D = (0.3105, 0.0, 0.40, 0.0, 0.39, 0.0, 0.078)
ALPHA = tuple(math.radians(a) for a in (90, -90, -90, 90, 90, -90, 0))
LIMITS_DEG = (170, 120, 170, 120, 170, 120, 170)
VEL_DEG_S = (110, 110, 128, 128, 204, 184, 184)


def dh_chain(q: np.ndarray) -> np.ndarray:
    """Standard DH: T = prod_i Rz(q_i) Tz(d_i) Tx(a_i = 0) Rx(alpha_i), base -> flange."""
    T = np.eye(4)
    for qi, d, a in zip(q, D, ALPHA, strict=True):
        cq, sq, ca, sa = math.cos(qi), math.sin(qi), math.cos(a), math.sin(a)
        A = np.array([[cq, -sq * ca, sq * sa, 0.0], [sq, cq * ca, -cq * sa, 0.0], [0.0, sa, ca, d], [0, 0, 0, 1.0]])
        T = T @ A
    return T


def test_committed_urdf_is_the_generator_output():
    assert M.URDF_PATH.read_text() == build_urdf.build(), "run python body/models/build_urdf.py"


def test_named_frames_and_aligned_joints(kin):
    m = kin.model
    for name in (
        "base_link",
        "lwr_base_link",
        "lwr_flange",
        "hand_tcp",
        "camera_optical_frame",
        "head_pan",
        "head_tilt",
        *(f"lwr_joint_{i}" for i in range(1, 8)),
    ):
        assert m.existFrame(name), name
    for j in range(1, m.njoints):
        assert m.joints[j].shortname() in ("JointModelRX", "JointModelRY", "JointModelRZ"), m.names[j]


def test_limits_are_the_published_ones(kin):
    arm = kin.arm_index
    np.testing.assert_allclose(kin.upper[arm], np.radians(LIMITS_DEG), atol=1e-9)
    np.testing.assert_allclose(kin.lower[arm], -np.radians(LIMITS_DEG), atol=1e-9)
    np.testing.assert_allclose(kin.velocity_limit[arm], np.radians(VEL_DEG_S), atol=1e-9)
    masses = [kin.model.inertias[kin.model.getJointId(f"lwr_joint_{i}")].mass for i in range(1, 7)]
    np.testing.assert_allclose(masses, [4, 4, 3, 2.7, 1.7, 1.8])


def test_flange_height_at_zero(kin):
    q = np.zeros(kin.model.nq)
    base = kin.frame_pose("lwr_base_link", q)
    flange = kin.frame_pose("lwr_flange", q)
    rel = np.linalg.inv(base) @ flange
    assert rel[2, 3] == pytest.approx(0.3105 + 0.40 + 0.39 + 0.078, abs=1e-12)
    assert rel[2, 3] == pytest.approx(1.1785, abs=1e-12)
    assert np.hypot(rel[0, 3], rel[1, 3]) < 1e-12


def test_fk_equals_standard_dh_at_random_configurations(kin):
    rng = np.random.default_rng(7)
    for _ in range(200):
        q = rng.uniform(kin.lower, kin.upper)
        rel = np.linalg.inv(kin.frame_pose("lwr_base_link", q)) @ kin.frame_pose("lwr_flange", q)
        T = dh_chain(q[kin.arm_index])
        assert np.abs(rel[:3, 3] - T[:3, 3]).max() < 1e-9
        assert np.abs(rel[:3, :3] - T[:3, :3]).max() < 1e-9


def test_table_extent_and_workspace():
    t = M.table_extent()
    assert t.x_min <= 0.0 and t.x_max >= 1.0
    for x in M.WORKSPACE_X:
        for y in M.WORKSPACE_Y:
            assert t.contains(x, y, margin=0.05)


def test_gravity_points_down(kin):
    assert np.allclose(kin.model.gravity.linear, [0, 0, -9.81])
    # Holding the arm up against gravity needs torque at the shoulder (joint 2) in any bent posture.
    q = kin.full_q([0, 0.9], np.radians([30, -50, -90, -95, 30, -40, 80]))
    assert abs(pin.computeGeneralizedGravity(kin.model, kin.model.createData(), q)[kin.arm_index[1]]) > 1.0
