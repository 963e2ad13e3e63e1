"""CAREN's kinematics with Pinocchio, loaded from the URDF: forward kinematics, frame Jacobians, the camera pose and
the pinhole projection of world points.

Conventions: the configuration ``q`` is Pinocchio's (``model.nq`` = 9 values, in the model's joint order); use
:meth:`Kinematics.full_q` / ``head_slice`` / ``arm_index`` instead of assuming an order. Poses are 4x4 homogeneous
matrices ``world_T_frame`` in base_link (Pinocchio's world). Jacobians are ``LOCAL_WORLD_ALIGNED``: the linear rows are
the velocity of the frame origin and the angular rows the angular velocity, both in base_link axes.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pinocchio as pin

from body import model as M
from lookreach.interfaces import CameraIntrinsics


class Kinematics:
    """A Pinocchio model of the whole robot plus the current configuration (set by the body every control period)."""

    def __init__(self, intrinsics: CameraIntrinsics, urdf_path: Path = M.URDF_PATH) -> None:
        self.model = pin.buildModelFromUrdf(str(urdf_path))
        self.data = self.model.createData()
        self.intrinsics = intrinsics
        m = self.model
        for name in (*M.HEAD_JOINTS, *M.ARM_JOINTS):
            if not m.existJointName(name):
                raise ValueError(f"{urdf_path}: joint {name!r} missing")
            if m.joints[m.getJointId(name)].nq != 1:
                raise ValueError(f"{urdf_path}: joint {name!r} is not a 1-DoF joint")
        self.head_index = np.array([m.joints[m.getJointId(n)].idx_q for n in M.HEAD_JOINTS])
        self.arm_index = np.array([m.joints[m.getJointId(n)].idx_q for n in M.ARM_JOINTS])
        self.frame_ids = {
            name: m.getFrameId(name)
            for name in (M.BASE_FRAME, M.ARM_BASE_FRAME, M.FLANGE_FRAME, M.HAND_FRAME, M.CAMERA_FRAME)
        }
        for name, fid in self.frame_ids.items():
            if fid >= m.nframes:
                raise ValueError(f"{urdf_path}: frame {name!r} missing")
        self.lower = m.lowerPositionLimit.copy()
        self.upper = m.upperPositionLimit.copy()
        self.velocity_limit = m.velocityLimit.copy()
        self.q = pin.neutral(m)
        self._stale = False  # True when data.oMf no longer holds every frame at self.q (after hand_state)
        self.update(self.q)

    # ---- configuration -------------------------------------------------------------------------------------------
    def full_q(self, head_q, arm_q) -> np.ndarray:
        q = np.empty(self.model.nq)
        q[self.head_index] = head_q
        q[self.arm_index] = arm_q
        return q

    def update(self, q: np.ndarray) -> None:
        """Set the current configuration and place every frame (``framesForwardKinematics``)."""
        self.q = np.array(q, dtype=float)
        pin.framesForwardKinematics(self.model, self.data, self.q)
        self._stale = False

    def _placed(self, q: np.ndarray | None) -> None:
        if q is not None and not np.array_equal(q, self.q):
            self.update(q)
        elif self._stale:
            self.update(self.q)

    # ---- forward kinematics --------------------------------------------------------------------------------------
    def frame_pose(self, name: str, q: np.ndarray | None = None) -> np.ndarray:
        """world_T_frame (4x4) of any URDF frame (link or joint name) at ``q`` (default: the current one)."""
        self._placed(q)
        fid = self.frame_ids.get(name)
        if fid is None:
            fid = self.model.getFrameId(name)
            if fid >= self.model.nframes:
                raise KeyError(f"no frame {name!r} in the model")
        return self.data.oMf[fid].homogeneous

    def hand_position(self, q: np.ndarray | None = None) -> np.ndarray:
        """hand_tcp in base_link [m] (the "proprioceptive" hand position of the Observation)."""
        self._placed(q)
        return self.data.oMf[self.frame_ids[M.HAND_FRAME]].translation.copy()

    def hand_pose(self, q: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """(position, rotation) of hand_tcp in base_link."""
        self._placed(q)
        T = self.data.oMf[self.frame_ids[M.HAND_FRAME]]
        return T.translation.copy(), T.rotation.copy()

    def hand_state(self, q: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(position, rotation, 6 x 7 arm Jacobian) of hand_tcp in one pass (the velocity IK's inputs).

        ``computeFrameJacobian`` runs the joint forward kinematics itself; the frame placement then follows from
        ``updateFramePlacement``.
        """
        fid = self.frame_ids[M.HAND_FRAME]
        J = pin.computeFrameJacobian(self.model, self.data, q, fid, pin.LOCAL_WORLD_ALIGNED)
        T = pin.updateFramePlacement(self.model, self.data, fid)
        # Only the joints and this frame are placed at q now: the next frame query re-runs the forward kinematics.
        self._stale = True
        return T.translation.copy(), T.rotation.copy(), J[:, self.arm_index]

    def gravity(self, q: np.ndarray) -> np.ndarray:
        """Generalised gravity torques g(q) (``computeGeneralizedGravity``) in Pinocchio's joint order."""
        return pin.computeGeneralizedGravity(self.model, self.data, q)

    # ---- camera --------------------------------------------------------------------------------------------------
    def camera_pose(self, q: np.ndarray | None = None) -> np.ndarray:
        """world_T_camera_optical_frame (4x4; optical frame: z forward, x right, y down)."""
        return self.frame_pose(M.CAMERA_FRAME, q).copy()

    def project(self, point, q: np.ndarray | None = None) -> np.ndarray:
        """Pixel (u, v) of a base_link point: p_c = R^T (p - t), (u, v) = (fx X/Z + cx, fy Y/Z + cy).

        ``point`` may be (3,) or (N, 3); points behind the camera (Z <= 0) give NaN.
        """
        T = self.camera_pose(q)
        P = np.atleast_2d(np.asarray(point, dtype=float))
        pc = (P - T[:3, 3]) @ T[:3, :3]
        K = self.intrinsics
        with np.errstate(divide="ignore", invalid="ignore"):
            z = np.where(pc[:, 2] > 1e-9, pc[:, 2], np.nan)
            uv = np.stack([K.fx * pc[:, 0] / z + K.cx, K.fy * pc[:, 1] / z + K.cy], axis=1)
        return uv[0] if np.ndim(point) == 1 else uv

    def gaze_on_table(self, head_q, q: np.ndarray | None = None, height: float = 0.0) -> np.ndarray | None:
        """Where the optical axis meets the table plane z = 0 (the paper's "gaze direction projected onto the table"),
        or the plane ``height`` above it; None if the camera looks at or above the horizon, or is not above that
        plane."""
        current = self.q.copy()
        full = (current if q is None else np.asarray(q, float)).copy()
        full[self.head_index] = head_q
        T = self.camera_pose(full)
        self.update(current)  # leave the current configuration as it was
        origin, axis = T[:3, 3], T[:3, 2]
        if axis[2] >= -1e-9 or origin[2] <= height:
            return None
        return origin - axis * ((origin[2] - height) / axis[2])

    def look_at(self, point, head_q0=(0.0, 0.6), iterations: int = 30, tol_px: float = 1e-6) -> np.ndarray:
        """Head angles (pan, tilt) that put ``point`` at the principal point (Gauss-Newton on the projection error,
        finite-difference Jacobian). The result is not clipped to the joint limits: check them to know whether the
        point can be looked at."""
        h = np.array(head_q0, dtype=float)
        base = self.q.copy()
        K = self.intrinsics
        target = np.array([K.cx, K.cy])
        q = base.copy()
        eps = 1e-6
        for _ in range(iterations):
            q[self.head_index] = h
            r = self.project(point, q) - target
            if not np.all(np.isfinite(r)):
                raise ValueError(f"look_at: {point} is behind the camera from head angles {h}")
            if np.hypot(*r) < tol_px:
                break
            J = np.empty((2, 2))
            for j in range(2):
                qj = q.copy()
                qj[self.head_index[j]] += eps
                J[:, j] = (self.project(point, qj) - target - r) / eps
            h = h - np.linalg.solve(J, r)
            h = (h + math.pi) % (2 * math.pi) - math.pi
        self.update(base)
        return h
