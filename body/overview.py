"""An outside view of the robot and the table for people: the same software renderer, seen from a virtual camera,
with the robot's gaze (optical axis and the camera's view on the table) drawn on top."""

from __future__ import annotations

import cv2
import numpy as np

from body.camera import Renderer, intrinsics_for

DEFAULT_EYE = (1.75, 1.05, 1.35)
DEFAULT_TARGET = (0.42, -0.08, 0.18)
GAZE_RGB = (255, 200, 0)


def look_at_pose(eye, target, up=(0.0, 0.0, 1.0)) -> np.ndarray:
    """world_T_optical of a camera at ``eye`` looking at ``target`` (optical frame: z forward, x right, y down)."""
    eye, target, up = (np.asarray(v, float) for v in (eye, target, up))
    z = target - eye
    z /= np.linalg.norm(z)
    x = np.cross(z, up)
    if np.linalg.norm(x) < 1e-9:
        raise ValueError("look_at_pose: the view direction is parallel to 'up'")
    x /= np.linalg.norm(x)
    y = np.cross(z, x)
    T = np.eye(4)
    T[:3, :3] = np.column_stack([x, y, z])
    T[:3, 3] = eye
    return T


def _on_table(origin: np.ndarray, direction: np.ndarray) -> np.ndarray | None:
    if direction[2] >= -1e-9:
        return None
    return origin - direction * (origin[2] / direction[2])


def render_overview(
    body, width: int = 640, height: int = 480, hfov_deg: float = 55.0, eye=DEFAULT_EYE, target=DEFAULT_TARGET
) -> np.ndarray:
    """RGB image of ``body`` (a :class:`body.robot.Body`) from outside, with its gaze on the table."""
    intr = intrinsics_for(width, height, hfov_deg)
    renderer = Renderer(intr)
    pose = look_at_pose(eye, target)
    body.kinematics.update(body.q)
    img = renderer.render(pose, body.world.solids(with_head=True))

    def pix(p):
        pc = (np.asarray(p) - pose[:3, 3]) @ pose[:3, :3]
        if pc[2] <= 1e-3:
            return None
        return (int(round(intr.fx * pc[0] / pc[2] + intr.cx)), int(round(intr.fy * pc[1] / pc[2] + intr.cy)))

    cam = body.kinematics.camera_pose()
    origin, R = cam[:3, 3], cam[:3, :3]
    K = body.intrinsics
    # The camera's view on the table: the rays through the image corners, where they meet z = 0.
    corners = []
    for u, v in ((-0.5, -0.5), (K.width - 0.5, -0.5), (K.width - 0.5, K.height - 0.5), (-0.5, K.height - 0.5)):
        ray = R @ np.array([(u - K.cx) / K.fx, (v - K.cy) / K.fy, 1.0])
        hit = _on_table(origin, ray / np.linalg.norm(ray))
        corners.append(None if hit is None else pix(hit))
    if all(c is not None for c in corners):
        cv2.polylines(img, [np.array(corners, np.int32)], True, GAZE_RGB, 1, cv2.LINE_AA)
    gaze = _on_table(origin, R[:, 2])
    a = pix(origin)
    b = pix(gaze) if gaze is not None else pix(origin + 1.5 * R[:, 2])
    if a is not None and b is not None:
        cv2.line(img, a, b, GAZE_RGB, 2, cv2.LINE_AA)
        if gaze is not None:
            cv2.circle(img, b, 5, GAZE_RGB, 2, cv2.LINE_AA)
    return img
