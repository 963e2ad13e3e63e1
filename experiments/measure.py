"""Ground-truth measurements with the robot's model (the experiment's view, never the brain's)."""

from __future__ import annotations

import math

import numpy as np

from body.kinematics import Kinematics


def with_head(kin: Kinematics, head_q) -> np.ndarray:
    """kin's current configuration with the head at ``head_q``."""
    q = kin.q.copy()
    q[kin.head_index] = head_q
    return q


def camera_pose(kin: Kinematics, head_q) -> np.ndarray:
    return kin.camera_pose(with_head(kin, head_q))


def gaze_error_deg(kin: Kinematics, head_q, point) -> float:
    """Angle between the camera's optical axis and the direction to ``point`` [deg]."""
    T = camera_pose(kin, head_q)
    d = np.asarray(point, float) - T[:3, 3]
    c = float(np.dot(d, T[:3, 2]) / np.linalg.norm(d))
    return math.degrees(math.acos(max(-1.0, min(1.0, c))))


def pixel_error(kin: Kinematics, head_q, point) -> float:
    """Distance of ``point``'s projection from the principal point [px] (inf if behind the camera)."""
    uv = kin.project(np.asarray(point, float), with_head(kin, head_q))
    K = kin.intrinsics
    d = float(np.hypot(uv[0] - K.cx, uv[1] - K.cy))
    return d if math.isfinite(d) else math.inf


def gaze_difference_deg(a, b) -> float:
    """|(pan, tilt)_a - (pan, tilt)_b| [deg]."""
    return math.degrees(float(np.linalg.norm(np.asarray(a, float) - np.asarray(b, float))))


def in_view(kin: Kinematics, head_q, point) -> bool:
    """Whether ``point`` projects into the camera image with the head at ``head_q`` (kin's configuration kept)."""
    current = kin.q.copy()
    uv = kin.project(np.asarray(point, float), with_head(kin, head_q))
    kin.update(current)
    K = kin.intrinsics
    return bool(np.isfinite(uv).all() and 0 <= uv[0] < K.width and 0 <= uv[1] < K.height)
