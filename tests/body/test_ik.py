"""The velocity IK: reaches workspace targets, keeps the hand pointing down, never leaves the joint limits."""

from __future__ import annotations

import numpy as np

from body import ik
from body import model as M
from body.robot import ARM_REST_DEG

CFG = ik.IKConfig()
DT = 0.01


def reach(kin, q, target, steps=900, speed=0.4, gain=3.0, tol=1e-4):
    """Closed loop as the brain would run it: v = gain (target - hand), capped at ``speed``; kinematic integration.
    Returns (q, final error, worst limit violation seen, max joint speed / limit)."""
    arm = kin.arm_index
    lo, hi, vmax = kin.lower[arm], kin.upper[arm], kin.velocity_limit[arm]
    rest = np.radians(ARM_REST_DEG)
    p, R, J = kin.hand_state(q)
    ref = p.copy()
    worst, speed_ratio = 0.0, 0.0
    for _ in range(steps):
        p, R, J = kin.hand_state(q)
        err = target - p
        if np.linalg.norm(err) < tol:
            break
        v = gain * err
        n = np.linalg.norm(v)
        if n > speed:
            v *= speed / n
        ref = ref + v * DT
        lead = ref - p
        if np.linalg.norm(lead) > 0.005:
            ref = p + lead * 0.005 / np.linalg.norm(lead)
        bounds = ik.joint_velocity_bounds(q[arm], lo, hi, vmax, DT, CFG.limit_margin)
        qd = ik.solve(J, p, R, v, ref, q[arm], rest, bounds, CFG)
        speed_ratio = max(speed_ratio, float(np.max(np.abs(qd) / vmax)))
        q = q.copy()
        q[arm] += qd * DT
        worst = max(worst, float(np.max(lo - q[arm])), float(np.max(q[arm] - hi)))
    p, R, _ = kin.hand_state(q)
    return q, float(np.linalg.norm(target - p)), worst, speed_ratio, R


def test_rest_posture_is_hand_down_over_the_workspace_centre(kin):
    q = kin.full_q([0, 0.9], np.radians(ARM_REST_DEG))
    p, R = kin.hand_pose(q)
    np.testing.assert_allclose(p, [0.6, 0.0, M.HAND_HEIGHT], atol=2e-4)
    assert R[2, 2] < -0.9999
    margin = np.minimum(q - kin.lower, kin.upper - q)[kin.arm_index]
    assert margin.min() > np.radians(20)


def test_200_random_targets_reached_within_1_mm(kin):
    rng = np.random.default_rng(2024)
    q = kin.full_q([0, 0.9], np.radians(ARM_REST_DEG))
    failures = []
    for _ in range(200):
        target = np.array([rng.uniform(*M.WORKSPACE_X), rng.uniform(*M.WORKSPACE_Y), M.HAND_HEIGHT])
        q, err, worst, speed_ratio, R = reach(kin, q, target)
        assert worst <= 0.0, f"joint limit violated by {worst} rad"
        assert speed_ratio <= 1.0 + 1e-12
        assert R[2, 2] < -0.999, "the hand stopped pointing down"
        if err >= 1e-3:
            failures.append((target, err))
    assert not failures, failures


def test_unreachable_target_saturates_without_leaving_the_limits(kin):
    q = kin.full_q([0, 0.9], np.radians(ARM_REST_DEG))
    # 1.5 m away: far beyond reach; the arm stretches towards it, limits hold, nothing blows up.
    q, err, worst, speed_ratio, _ = reach(kin, q, np.array([1.9, 0.6, 0.1]), steps=400)
    assert worst <= 0.0 and speed_ratio <= 1.0 + 1e-12
    assert np.all(np.isfinite(q)) and err > 0.3


def test_null_space_projector_uses_the_undamped_pseudo_inverse():
    rng = np.random.default_rng(5)
    J = rng.normal(size=(5, 7))
    J_dls, N = ik.dls_and_projector(J, CFG)
    np.testing.assert_allclose(J @ N, 0.0, atol=1e-12)  # a true projector onto the null space
    np.testing.assert_allclose(N @ N, N, atol=1e-12)
    # Near a singularity the damped inverse differs from the pseudo-inverse, the projector does not change.
    Js = J.copy()
    Js[4] = Js[3] + 1e-4 * rng.normal(size=7)
    J_dls, N = ik.dls_and_projector(Js, CFG)
    assert np.abs(J_dls - np.linalg.pinv(Js)).max() > 1.0
    np.testing.assert_allclose(Js @ N, 0.0, atol=1e-9)


def test_velocity_bounds_keep_references_inside():
    q = np.array([0.0, 1.0, -1.0])
    lo, hi = ik.joint_velocity_bounds(q, -np.ones(3) * 1.05, np.ones(3) * 1.05, np.ones(3) * 2.0, 0.01, 0.02)
    assert np.all(q + hi * 0.01 <= 1.03 + 1e-12) and np.all(q + lo * 0.01 >= -1.03 - 1e-12)
    assert hi[0] == 2.0 and lo[0] == -2.0
    # A reference outside the band may only come back.
    lo, hi = ik.joint_velocity_bounds(np.array([1.2]), -np.ones(1), np.ones(1), np.ones(1), 0.01, 0.0)
    assert hi[0] <= 0.0 and lo[0] <= hi[0]
