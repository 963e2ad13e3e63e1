"""Cartesian hand velocity -> arm joint velocities (the body's "Cartesian servo").

Task (5-D): the hand_tcp linear velocity (3 rows) and the two angular-velocity components about the horizontal base
axes (2 rows), which tilt the hand's pointing axis; the rotation about the vertical (yaw) is left free. With 7 joints
that leaves 2 degrees of redundancy for a posture task.

    xdot*   = [v_cmd + K_p (p_ref - p);  K_o (z_hand x z_down)_xy]
    qdot    = J#_dls xdot* + N qdot_0,           N = I - J+ J,   qdot_0 = -K_n W (q - q_rest)

``J#_dls = V diag(s / (s^2 + lambda^2)) U^T`` is the damped least-squares inverse with the damping raised only near a
singularity (lambda^2 = lambda_max^2 (1 - (s_min / eps)^2) for s_min < eps, Nakamura & Hanafusa 1986, Maciejewski
1988). The null-space projector uses the *undamped*, SVD-truncated pseudo-inverse J+: with the damped one, N is not a
projector and the posture term leaks into the task (the hand then stalls short of many targets).

Joint limits (position and velocity) are never violated: each joint's velocity is bounded by its velocity limit and
by what keeps the joint reference inside [lower + margin, upper - margin] during this control period. A joint whose
velocity would leave its bound is saturated at the bound and taken out of the solution, and the task is re-solved
with the remaining joints (the "saturation in the null space" idea of Flacco, De Luca & Khatib 2012, without their
task scaling); a final clip guarantees the bound if the remaining joints cannot absorb it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class IKConfig:
    """Parameters of the velocity IK (units: 1/s for gains, rad for angles)."""

    position_gain: float = 20.0  # K_p: pulls the hand to its reference (removes integration drift)
    orientation_gain: float = 10.0  # K_o: keeps the hand pointing down
    posture_gain: float = 2.0  # K_n: null-space pull toward the rest posture
    damping_max: float = 0.05  # lambda_max of the damped least squares
    singular_threshold: float = 0.08  # eps: the damping starts when the smallest singular value falls below this
    truncation: float = 1e-5  # singular values below this do not count in J+ (null-space projector)
    limit_margin: float = math.radians(2.0)  # keep the joint references this far inside the position limits
    max_saturation_rounds: int = 7


def dls_and_projector(J: np.ndarray, cfg: IKConfig) -> tuple[np.ndarray, np.ndarray]:
    """(J#_dls, N) from one SVD of J (m x n): damped inverse and the undamped (SVD-truncated) null-space projector."""
    U, s, Vt = np.linalg.svd(J, full_matrices=False)
    s_min = s[-1] if s.size else 0.0
    lam2 = 0.0
    if s_min < cfg.singular_threshold:
        lam2 = cfg.damping_max**2 * (1.0 - (s_min / cfg.singular_threshold) ** 2)
    J_dls = (Vt.T * (s / (s * s + lam2))) @ U.T
    keep = s > cfg.truncation
    Vr = Vt[keep]
    N = np.eye(J.shape[1]) - Vr.T @ Vr
    return J_dls, N


def joint_velocity_bounds(
    q_ref: np.ndarray, lower: np.ndarray, upper: np.ndarray, vmax: np.ndarray, dt: float, margin: float
) -> tuple[np.ndarray, np.ndarray]:
    """Per-joint [lo, hi] velocity bounds for one period dt: |qdot| <= vmax and q_ref + qdot dt in [lower, upper]
    shrunk by ``margin`` (a reference already outside is only allowed to move back)."""
    lo = np.maximum(-vmax, (lower + margin - q_ref) / dt)
    hi = np.minimum(vmax, (upper - margin - q_ref) / dt)
    # Outside the band on the low side lo > 0 (must come back), on the high side hi < 0; keep lo <= hi.
    lo = np.minimum(lo, np.maximum(hi, 0.0))
    hi = np.maximum(hi, np.minimum(lo, 0.0))
    return lo, hi


def task_error(p: np.ndarray, R: np.ndarray, p_ref: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """(position error p_ref - p, pointing error z_hand x z_down restricted to the base x/y axes)."""
    # z_hand x (0, 0, -1) = (-z_y, z_x, 0), written out: numpy's cross costs more than the rest of the task error.
    return p_ref - p, np.array([-R[1, 2], R[0, 2]])


def solve(
    J6: np.ndarray,
    p: np.ndarray,
    R: np.ndarray,
    v_cmd: np.ndarray,
    p_ref: np.ndarray,
    q: np.ndarray,
    q_rest: np.ndarray,
    bounds: tuple[np.ndarray, np.ndarray],
    cfg: IKConfig,
    weights: np.ndarray | None = None,
) -> np.ndarray:
    """Joint velocities for the hand velocity ``v_cmd`` (see the module docstring).

    J6: 6 x 7 hand Jacobian (LOCAL_WORLD_ALIGNED); p, R: hand pose; p_ref: hand reference; q: measured arm joints;
    q_rest: posture; bounds: (lo, hi) from :func:`joint_velocity_bounds`; weights: posture weights (default 1).
    """
    e_p, e_o = task_error(p, R, p_ref)
    xd = np.concatenate([v_cmd + cfg.position_gain * e_p, cfg.orientation_gain * e_o])
    J = np.vstack([J6[:3], J6[3:5]])
    w = 1.0 if weights is None else weights
    qd0 = -cfg.posture_gain * w * (q - q_rest)
    lo, hi = bounds
    n = J.shape[1]
    free = np.ones(n, dtype=bool)
    qd = np.zeros(n)
    qd_sat = np.zeros(n)
    for _ in range(cfg.max_saturation_rounds + 1):
        Jf = J[:, free]
        J_dls, N = dls_and_projector(Jf, cfg)
        residual = xd - J[:, ~free] @ qd_sat[~free]
        qd = qd_sat.copy()
        qd[free] = J_dls @ residual + N @ qd0[free]
        over = np.maximum(qd - hi, lo - qd)
        over[~free] = 0.0
        if over.max() <= 1e-12 or free.sum() <= 1:
            break
        k = int(np.argmax(over))
        free[k] = False
        qd_sat[k] = min(max(qd[k], lo[k]), hi[k])
    return np.clip(qd, lo, hi)
