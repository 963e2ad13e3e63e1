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

    @property
    def radius(self) -> float:
        """Radius of a sphere about the origin that holds the solid (for frustum culling)."""
        if self.kind == "box":
            return 0.5 * math.hypot(*self.size)
        if self.kind == "cylinder":
            return math.hypot(self.size[0], 0.5 * self.size[1])
        return self.size[0]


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
        self._rim_cache: tuple | None = None
        self._box_cache: tuple | None = None
        K = intrinsics
        self._ray = (1.0 / K.fx, -K.cx / K.fx, 1.0 / K.fy, -K.cy / K.fy)  # pixel -> ray: (ax u + bx, ay v + by, 1)
        self._focal, self._principal = np.array([K.fx, K.fy]), np.array([K.cx, K.cy])
        self._background = np.empty((intrinsics.height, intrinsics.width, 3), np.uint8)
        self._background[:] = style.background
        # Inward unit normals (x or y, z) of the four side planes of the view frustum, in the optical frame.
        K = intrinsics
        left, right = (K.cx + 0.5) / K.fx, (K.width - 0.5 - K.cx) / K.fx
        top, bottom = (K.cy + 0.5) / K.fy, (K.height - 0.5 - K.cy) / K.fy
        self._side_planes = [
            (1.0 / math.hypot(1, left), left / math.hypot(1, left)),
            (-1.0 / math.hypot(1, right), right / math.hypot(1, right)),
        ]
        self._top_planes = [
            (1.0 / math.hypot(1, top), top / math.hypot(1, top)),
            (-1.0 / math.hypot(1, bottom), bottom / math.hypot(1, bottom)),
        ]

    # ---- helpers -------------------------------------------------------------------------------------------------
    def _shades_of(self, rgb: np.ndarray, normals_world: np.ndarray) -> list[tuple[int, int, int]]:
        """Lambert, row by row: colour * (ambient + diffuse * max(0, n . l)); hue and saturation are kept."""
        k = self.style.ambient + self.style.diffuse * np.maximum(0.0, normals_world @ self._light)
        return [tuple(row) for row in np.minimum(255, rgb * k[:, None]).astype(int).tolist()]

    def _pixels(self, pc: np.ndarray) -> np.ndarray:
        """Fixed-point pixel coordinates (N x 2 int32) of camera-frame points with Z >= near."""
        # (f X / Z + c) * 2^shift, rounded and clipped, for both coordinates at once (the same operations in the same
        # order per value as one coordinate at a time).
        uv = np.multiply(pc[:, :2], self._focal)
        uv /= pc[:, 2:3]
        uv += self._principal
        uv *= _SCALE
        np.rint(uv, out=uv)
        np.maximum(uv, -_LIMIT, out=uv)
        np.minimum(uv, _LIMIT, out=uv)
        return uv.astype(np.int32)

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
    # Boxes, cylinders and spheres are projected and shaded kind by kind, all at once per frame (array operations
    # over all of them instead of one set per solid: in a frame of CAREN's world most of the time went into per-solid
    # Python overhead); only the fills run one by one, in the painter's order.

    def _box_corners(self, key: tuple) -> tuple[np.ndarray, np.ndarray]:
        """(corners in the boxes' own frames, the colour of each face) for ((size, rgb), ...), kept for the last key."""
        if self._box_cache is None or self._box_cache[0] != key:
            local = _CORNERS[None] * np.array([size for size, _ in key])[:, None, :]
            rgb = np.repeat(np.array([rgb for _, rgb in key], float), 6, axis=0)
            self._box_cache = (key, local, rgb)
        return self._box_cache[1], self._box_cache[2]

    def _boxes(self, boxes: list[Solid], R: np.ndarray, t: np.ndarray, eye: np.ndarray) -> list:
        """Per box: the faces to fill, each (fixed-point polygon, shade), near-plane clipped where needed."""
        if not boxes:
            return []
        poses = np.array([s.pose for s in boxes])
        rot = poses[:, :3, :3]
        local, rgb = self._box_corners(tuple((s.size, s.rgb) for s in boxes))
        corners = local @ rot.transpose(0, 2, 1)
        corners += poses[:, None, :3, 3]
        normals = BOX_NORMALS[None] @ rot.transpose(0, 2, 1)
        centres = np.add.reduce(corners[:, BOX_FACES], axis=2) / 4.0  # the faces' mean corners (what mean computes)
        facing = np.einsum("bij,bij->bi", normals, eye - centres) > 0.0
        corners_c = (corners - t) @ R
        all_front = corners_c[:, :, 2].min(axis=1) >= self.near
        pix = np.ascontiguousarray(self._pixels(corners_c.reshape(-1, 3)).reshape(len(boxes), 8, 2)[:, BOX_FACES])
        shades = self._shades_of(rgb, normals.reshape(-1, 3))  # face f of box b at 6 b + f
        out = []
        for b, (front, face_on) in enumerate(zip(all_front.tolist(), facing.tolist(), strict=True)):
            faces = []
            for f in (f for f in range(6) if face_on[f]):
                if front:
                    pts = pix[b, f]
                else:
                    poly = self._clip_near(corners_c[b, BOX_FACES[f]])
                    if len(poly) < 3:
                        continue
                    pts = self._pixels(poly)
                faces.append((pts, shades[6 * b + f]))
            out.append(faces)
        return out

    def _rims(self, sizes: tuple) -> tuple[np.ndarray, np.ndarray]:
        """(sizes as an array, the cylinders' two rims in their own frames), kept for the last set of sizes (the
        robot's cylinders are the same from frame to frame)."""
        if self._rim_cache is None or self._rim_cache[0] != sizes:
            n = len(self._ring)
            size = np.array(sizes)
            rim_local = np.empty((len(sizes), 2 * n, 3))
            rim_local[:, :, :2] = np.concatenate([self._ring, self._ring])[None] * size[:, 0, None, None]
            rim_local[:, :n, 2] = -0.5 * size[:, 1, None]
            rim_local[:, n:, 2] = 0.5 * size[:, 1, None]
            self._rim_cache = (sizes, size, rim_local)
        return self._rim_cache[1], self._rim_cache[2]

    def _cylinders(self, cylinders: list[Solid], R: np.ndarray, t: np.ndarray, eye: np.ndarray) -> list:
        """Per cylinder: the convex hull of its rims with the side's shade, and the cap facing the eye (if any)."""
        if not cylinders:
            return []
        n = len(self._ring)
        sizes = tuple(s.size for s in cylinders)  # (radius, length) each
        size, rim_local = self._rims(sizes)
        poses = np.array([s.pose for s in cylinders])
        rot, centre = poses[:, :3, :3], poses[:, :3, 3]
        rim_c = (rim_local @ rot.transpose(0, 2, 1) + centre[:, None, :] - t) @ R
        front = rim_c[:, :, 2].min(axis=1) >= self.near
        pix = self._pixels(np.where(front[:, None, None], rim_c, 1.0).reshape(-1, 3)).reshape(len(cylinders), 2 * n, 2)
        axis = rot[:, :, 2]
        view = eye - centre
        along = np.einsum("bi,bi->b", view, axis)
        # Side shade: the side's normal most facing the eye, i.e. the view direction without its axial part.
        side = view - axis * along[:, None]
        norm = np.linalg.norm(side, axis=1)
        side = np.where(norm[:, None] > 1e-12, side / np.where(norm > 1e-12, norm, 1.0)[:, None], axis)
        top = along - size[:, 1] / 2
        bottom = -along - size[:, 1] / 2
        cap = np.where(top[:, None] > 0.0, axis, -axis)
        rgb = np.array([s.rgb for s in cylinders], float)
        shades = self._shades_of(np.concatenate([rgb, rgb]), np.concatenate([side, cap]))
        out = []
        for c in range(len(cylinders)):
            if not front[c]:
                out.append(None)
                continue
            fills = [(cv2.convexHull(pix[c]), shades[c])]
            if top[c] > 0.0:
                fills.append((np.ascontiguousarray(pix[c, n:]), shades[len(cylinders) + c]))
            elif bottom[c] > 0.0:
                fills.append((np.ascontiguousarray(pix[c, :n]), shades[len(cylinders) + c]))
            out.append(fills)
        return out

    def _spheres(self, spheres: list[Solid], R: np.ndarray, t: np.ndarray) -> list:
        """Per sphere: its exact silhouette, the ellipse of rays m with (c.m)^2 >= (|c|^2 - r^2)|m|^2 (the tangent
        cone) in pixels, as cv2.ellipse's (centre, axes, angle) in fixed point, or None if it is not drawn.

        With the ray of pixel (u, v) m = (ax u + bx, ay v + by, 1) the cone is the conic
        a11 u^2 + 2 a12 u v + a22 v^2 + 2 b1 u + 2 b2 v + c33 >= 0; its 2 x 2 algebra is written out in floats (a
        handful of spheres per frame: numpy's stacked solve and eigh cost more than all of it)."""
        if not spheres:
            return []
        ax, bx, ay, by = self._ray
        lim = _LIMIT / _SCALE
        out: list = []
        centres = ((np.array([s.pose[:3, 3] for s in spheres]) - t) @ R).tolist()
        for s, (X, Y, Z) in zip(spheres, centres, strict=True):
            r = s.size[0]
            k = X * X + Y * Y + Z * Z - r * r
            p, q, w = X * ax, Y * ay, X * bx + Y * by + Z  # c.m = p u + q v + w
            a11, a22, a12 = p * p - k * ax * ax, q * q - k * ay * ay, p * q
            b1, b2 = p * w - k * ax * bx, q * w - k * ay * by
            c33 = w * w - k * (bx * bx + by * by + 1.0)
            det = a11 * a22 - a12 * a12
            # Drawn: in front of the near plane, with a bounded inside (negative definite: the conic is an ellipse).
            if not (Z - r >= self.near and a11 < 0.0 and det > 0.0):
                out.append(None)
                continue
            u0, v0 = (a12 * b2 - a22 * b1) / det, (a12 * b1 - a11 * b2) / det
            f0 = a11 * u0 * u0 + 2.0 * a12 * u0 * v0 + a22 * v0 * v0 + 2.0 * (b1 * u0 + b2 * v0) + c33  # > 0 inside
            mean, half = 0.5 * (a11 + a22), math.hypot(0.5 * (a11 - a22), a12)
            w0, w1 = mean - half, mean + half  # eigenvalues, w0 <= w1 < 0
            if not (f0 > 0.0 and w1 < 0.0):
                out.append(None)
                continue
            A0, A1 = math.sqrt(f0 / -w0), math.sqrt(f0 / -w1)
            if max(abs(u0), abs(v0), A0, A1) > lim:
                out.append(None)
                continue
            # The axis of w0 (the shorter one), from the better conditioned row of (A - w0 I) v = 0.
            vx, vy = (a12, w0 - a11) if a11 - w0 >= a22 - w0 else (w0 - a22, a12)
            out.append(
                (
                    (round(u0 * _SCALE), round(v0 * _SCALE)),
                    (round(A0 * _SCALE), round(A1 * _SCALE)),
                    math.degrees(math.atan2(vy, vx)),
                )
            )
        return out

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
        layers, depth = [s.layer for s in solids], (-pc[:, 2]).tolist()
        order = sorted(np.flatnonzero(visible).tolist(), key=lambda i: (layers[i], depth[i]))
        # Geometry of all boxes and cylinders at once (the eye is the camera's origin), then of all spheres, then the
        # fills in the painter's order.
        fills = {}
        for kind, batch in (("box", self._boxes), ("cylinder", self._cylinders)):
            mine = [i for i in order if solids[i].kind == kind]
            fills.update(zip(mine, batch([solids[i] for i in mine], R, t, t), strict=True))
        balls = [i for i in order if solids[i].kind == "sphere"]
        ellipses = dict(zip(balls, self._spheres([solids[i] for i in balls], R, t), strict=True))
        for i in order:
            if i in ellipses:
                if ellipses[i] is not None:
                    # Flat, at the colour of a face lit head-on: a sphere's hue and saturation read as specified.
                    centre, axes, angle = ellipses[i]
                    cv2.ellipse(
                        img,
                        centre,
                        axes,
                        angle,
                        0.0,
                        360.0,
                        tuple(int(v) for v in solids[i].rgb),
                        -1,
                        cv2.LINE_8,
                        _SHIFT,
                    )
                continue
            for pts, shade in fills[i] or ():
                cv2.fillConvexPoly(img, pts, shade, cv2.LINE_8, _SHIFT)
        return img
