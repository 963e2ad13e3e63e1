"""A pinhole camera and a small software renderer (numpy + OpenCV polygon fills) for CAREN's world.

Projection (ROS ``CameraInfo`` / OpenCV convention, no distortion): a point p_c = (X, Y, Z) in the optical frame
(z forward, x right, y down) lands on pixel (u, v) = (fx X / Z + cx, fy Y / Z + cy), pixel centres at integer
coordinates, so the image centre is ((W - 1) / 2, (H - 1) / 2). ``fx = W / (2 tan(hfov / 2))``, square pixels.

Rendering: every solid is drawn as its exact silhouette (box faces, the convex hull of a cylinder's two rims, the
ellipse a sphere projects to) with flat Lambert shading, by the painter's algorithm: solids are sorted far to near by
the depth of their centre and drawn in that order, in three layers (everything below the table top, the table top,
everything above it), which is correct for a camera above the table looking at objects standing on it. Faces that
cross the near plane are clipped against it (Sutherland-Hodgman); cylinders and spheres that cross it are skipped.
Vertices are given to OpenCV with 4 fractional bits (``shift``), so silhouettes are placed to 1/16 px.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from functools import cached_property

import cv2
import numpy as np

from lookreach.interfaces import CameraIntrinsics

_SHIFT = 4
_SCALE = float(1 << _SHIFT)
_LIMIT = 2.0e6  # keep fixed-point coordinates well inside int32 after the shift

BOX_FACES = np.array(
    # corner index = 4 * (x > 0) + 2 * (y > 0) + (z > 0); each face counter-clockwise seen from outside
    [[0, 1, 3, 2], [4, 6, 7, 5], [0, 4, 5, 1], [2, 3, 7, 6], [0, 2, 6, 4], [1, 5, 7, 3]]
)
BOX_NORMALS = np.array([[-1, 0, 0], [1, 0, 0], [0, -1, 0], [0, 1, 0], [0, 0, -1], [0, 0, 1]], dtype=float)
_CORNERS = np.array([[(i >> 2) & 1, (i >> 1) & 1, i & 1] for i in range(8)], dtype=float) - 0.5


def intrinsics_for(width: int, height: int, hfov_deg: float) -> CameraIntrinsics:
    """Intrinsics of an ideal centred pinhole camera with the given horizontal field of view."""
    fx = width / (2.0 * math.tan(math.radians(hfov_deg) / 2.0))
    return CameraIntrinsics(width=width, height=height, fx=fx, fy=fx, cx=(width - 1) / 2.0, cy=(height - 1) / 2.0)


@dataclass(frozen=True)
class Solid:
    """One solid to draw: ``kind`` in {box, cylinder, sphere}, ``pose`` = world_T_solid (4x4, the solid centred at its
    origin; a cylinder along its local z), ``size`` = (sx, sy, sz) / (radius, length) / (radius,), ``rgb`` 0..255 and
    ``layer`` (0: below the table top, 1: the table top, 2: above)."""

    kind: str
    pose: np.ndarray
    size: tuple[float, ...]
    rgb: tuple[int, int, int]
    layer: int = 2

    # World-frame geometry, computed on first use (static solids are drawn every frame without recomputing it).
    @cached_property
    def radius(self) -> float:
        """Radius of a sphere about the origin that holds the solid (for frustum culling)."""
        if self.kind == "box":
            return 0.5 * float(np.linalg.norm(self.size))
        if self.kind == "cylinder":
            return math.hypot(self.size[0], 0.5 * self.size[1])
        return self.size[0]

    @cached_property
    def corners(self) -> np.ndarray:
        """Box: the 8 corners in the world frame."""
        return (_CORNERS * np.asarray(self.size)) @ self.pose[:3, :3].T + self.pose[:3, 3]

    @cached_property
    def normals(self) -> np.ndarray:
        """Box: the 6 outward face normals in the world frame."""
        return BOX_NORMALS @ self.pose[:3, :3].T

    @cached_property
    def face_centres(self) -> np.ndarray:
        return self.corners[BOX_FACES].mean(axis=1)


@dataclass(frozen=True)
class RenderStyle:
    """Colours and light of the renderer."""

    background: tuple[int, int, int] = (168, 172, 178)  # walls / sky, low saturation
    ambient: float = 0.70
    diffuse: float = 0.30
    light: tuple[float, float, float] = (0.35, 0.25, 1.0)  # direction towards the light, base_link
    cylinder_sides: int = 16


class Renderer:
    """Draws lists of :class:`Solid` into an RGB image seen from a camera pose."""

    def __init__(self, intrinsics: CameraIntrinsics, near: float = 0.02, style: RenderStyle = RenderStyle()) -> None:
        self.intrinsics = intrinsics
        self.near = near
        self.style = style
        light = np.array(style.light, float)
        self._light = light / np.linalg.norm(light)
        a = np.linspace(0.0, 2.0 * math.pi, style.cylinder_sides, endpoint=False)
        self._ring = np.stack([np.cos(a), np.sin(a)], axis=1)
        self._background = np.empty((intrinsics.height, intrinsics.width, 3), np.uint8)
        self._background[:] = style.background
        # Inward unit normals (x or y, z) of the four side planes of the view frustum, in the optical frame.
        K = intrinsics
        left, right = (K.cx + 0.5) / K.fx, (K.width - 0.5 - K.cx) / K.fx
        top, bottom = (K.cy + 0.5) / K.fy, (K.height - 0.5 - K.cy) / K.fy
        self._side_planes = [(1.0 / math.hypot(1, left), left / math.hypot(1, left)),
                             (-1.0 / math.hypot(1, right), right / math.hypot(1, right))]
        self._top_planes = [(1.0 / math.hypot(1, top), top / math.hypot(1, top)),
                            (-1.0 / math.hypot(1, bottom), bottom / math.hypot(1, bottom))]

    # ---- helpers -------------------------------------------------------------------------------------------------
    def _shade(self, rgb, normal_world: np.ndarray) -> tuple[int, int, int]:
        """Lambert: colour * (ambient + diffuse * max(0, n . l)); hue and saturation are kept."""
        k = self.style.ambient + self.style.diffuse * max(0.0, float(normal_world @ self._light))
        return (min(255, int(rgb[0] * k)), min(255, int(rgb[1] * k)), min(255, int(rgb[2] * k)))

    def _shades(self, rgb, normals_world: np.ndarray) -> list[tuple[int, int, int]]:
        k = self.style.ambient + self.style.diffuse * np.maximum(0.0, normals_world @ self._light)
        c = np.minimum(255, (np.asarray(rgb, float)[None, :] * k[:, None])).astype(int)
        return [tuple(row) for row in c.tolist()]

    def _pixels(self, pc: np.ndarray) -> np.ndarray:
        """Fixed-point pixel coordinates (N x 2 int32) of camera-frame points with Z >= near."""
        K = self.intrinsics
        z = pc[:, 2]
        uv = np.empty((pc.shape[0], 2))
        uv[:, 0] = K.fx * pc[:, 0] / z + K.cx
        uv[:, 1] = K.fy * pc[:, 1] / z + K.cy
        return np.clip(np.rint(uv * _SCALE), -_LIMIT, _LIMIT).astype(np.int32)

    def _clip_near(self, poly: np.ndarray) -> np.ndarray:
        """Sutherland-Hodgman clip of a camera-frame polygon (N x 3) against the plane Z = near."""
        out = []
        n = len(poly)
        near = self.near
        for i in range(n):
            a, b = poly[i], poly[(i + 1) % n]
            ina, inb = a[2] >= near, b[2] >= near
            if ina:
                out.append(a)
            if ina != inb:
                t = (near - a[2]) / (b[2] - a[2])
                out.append(a + t * (b - a))
        return np.array(out) if out else np.empty((0, 3))

    # ---- solids --------------------------------------------------------------------------------------------------
    def _box(self, img, s: Solid, R: np.ndarray, t: np.ndarray, eye: np.ndarray) -> None:
        corners_c = (s.corners - t) @ R
        normals_w = s.normals
        facing = np.einsum("ij,ij->i", normals_w, eye - s.face_centres) > 0.0
        all_front = bool(corners_c[:, 2].min() >= self.near)
        pix = self._pixels(corners_c) if all_front else None
        shades = self._shades(s.rgb, normals_w)
        for f in np.flatnonzero(facing):
            if all_front:
                pts = pix[BOX_FACES[f]]
            else:
                poly = self._clip_near(corners_c[BOX_FACES[f]])
                if len(poly) < 3:
                    continue
                pts = self._pixels(poly)
            cv2.fillConvexPoly(img, pts, shades[f], cv2.LINE_8, _SHIFT)

    def _cylinder(self, img, s: Solid, R: np.ndarray, t: np.ndarray, eye: np.ndarray) -> None:
        pose = s.pose
        r, length = s.size
        axis = pose[:3, 2]
        centre = pose[:3, 3]
        n = len(self._ring)
        rim_local = np.empty((2 * n, 3))
        rim_local[:n, :2] = rim_local[n:, :2] = self._ring * r
        rim_local[:n, 2] = -0.5 * length
        rim_local[n:, 2] = 0.5 * length
        rim_w = rim_local @ pose[:3, :3].T + centre
        rim_c = (rim_w - t) @ R
        if np.any(rim_c[:, 2] < self.near):
            return
        pix = self._pixels(rim_c)
        hull = cv2.convexHull(pix)
        # Side shade: the side's normal most facing the eye, i.e. the view direction without its axial part.
        view = eye - centre
        side_n = view - axis * float(view @ axis)
        nn = np.linalg.norm(side_n)
        side_n = side_n / nn if nn > 1e-12 else axis
        cv2.fillConvexPoly(img, hull, self._shade(s.rgb, side_n), cv2.LINE_8, _SHIFT)
        top = float(view @ axis) - length / 2
        bottom = -float(view @ axis) - length / 2
        if top > 0.0:
            cv2.fillConvexPoly(img, pix[n:], self._shade(s.rgb, axis), cv2.LINE_8, _SHIFT)
        elif bottom > 0.0:
            cv2.fillConvexPoly(img, pix[:n], self._shade(s.rgb, -axis), cv2.LINE_8, _SHIFT)

    def _sphere(self, img, s: Solid, R: np.ndarray, t: np.ndarray, eye: np.ndarray) -> None:
        """The exact silhouette: rays m with (c.m)^2 >= (|c|^2 - r^2)|m|^2 (the tangent cone), an ellipse in pixels."""
        r = s.size[0]
        c = (s.pose[:3, 3] - t) @ R
        if c[2] - r < self.near:
            return
        K = self.intrinsics
        # Ray of pixel (u, v): m = ((u - cx)/fx, (v - cy)/fy, 1). Write the cone as a conic in (u, v).
        cc = float(c @ c) - r * r
        Q = np.outer(c, c) - cc * np.eye(3)  # m^T Q m >= 0 inside
        Kinv = np.array([[1.0 / K.fx, 0.0, -K.cx / K.fx], [0.0, 1.0 / K.fy, -K.cy / K.fy], [0.0, 0.0, 1.0]])
        C = Kinv.T @ Q @ Kinv
        A2 = C[:2, :2]
        b = C[:2, 2]
        try:
            centre = -np.linalg.solve(A2, b)
        except np.linalg.LinAlgError:
            return
        f0 = float(centre @ A2 @ centre + 2 * b @ centre + C[2, 2])  # value of the conic at the centre (> 0)
        w, V = np.linalg.eigh(A2)
        if f0 <= 0.0 or np.any(w >= 0.0):  # inside must be a bounded region: A2 negative definite
            return
        axes = np.sqrt(f0 / -w)
        angle = math.degrees(math.atan2(V[1, 0], V[0, 0]))
        if np.any(np.abs(centre) > _LIMIT / _SCALE) or np.any(axes > _LIMIT / _SCALE):
            return
        # Flat, at the colour of a face lit head-on: a sphere's hue and saturation then read exactly as specified.
        colour = tuple(int(c) for c in s.rgb)
        cv2.ellipse(img, (int(round(centre[0] * _SCALE)), int(round(centre[1] * _SCALE))),
                    (int(round(axes[0] * _SCALE)), int(round(axes[1] * _SCALE))), angle, 0.0, 360.0, colour, -1,
                    cv2.LINE_8, _SHIFT)

    # ---- frame ---------------------------------------------------------------------------------------------------
    def render(self, world_T_camera: np.ndarray, solids: list[Solid], out: np.ndarray | None = None) -> np.ndarray:
        """Image (H x W x 3 uint8 RGB) of ``solids`` seen from the camera pose (optical frame, base_link)."""
        img = self._background.copy() if out is None else out
        if out is not None:
            np.copyto(out, self._background)
        R = world_T_camera[:3, :3]
        t = world_T_camera[:3, 3]
        centres = np.array([s.pose[:3, 3] for s in solids]) if solids else np.empty((0, 3))
        radii = np.array([s.radius for s in solids])
        pc = (centres - t) @ R
        # Frustum culling with bounding spheres: drop what lies wholly behind the near plane or beside the view.
        visible = pc[:, 2] + radii >= self.near
        for nx, nz in self._side_planes:
            visible &= pc[:, 0] * nx + pc[:, 2] * nz >= -radii
        for ny, nz in self._top_planes:
            visible &= pc[:, 1] * ny + pc[:, 2] * nz >= -radii
        order = sorted(np.flatnonzero(visible), key=lambda i: (solids[i].layer, -pc[i, 2]))
        draw = {"box": self._box, "cylinder": self._cylinder, "sphere": self._sphere}
        for i in order:
            s = solids[i]
            draw[s.kind](img, s, R, t, t)
        return img
