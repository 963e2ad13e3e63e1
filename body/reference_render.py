"""A slow, obviously-correct reference renderer: one ray per pixel, nearest hit per pixel (a z-buffer), flat colours.

It draws the same :class:`body.camera.Solid` lists as :class:`body.camera.Renderer`; the tests compare the two (the
painter's algorithm must give the same silhouettes and occlusions) and the benchmark uses it as the baseline.
Ray-solid intersections in each solid's frame: sphere |o + t d|^2 = r^2; box by slabs; cylinder x^2 + y^2 = r^2 with
|z| <= l/2, plus its two caps.
"""

from __future__ import annotations

import numpy as np


def raycast(intrinsics, world_T_camera: np.ndarray, solids, background=(168, 172, 178)) -> np.ndarray:
    """The baseline renderer: one ray per pixel, nearest hit per pixel (z-buffer), flat colours."""
    K = intrinsics
    u, v = np.meshgrid(np.arange(K.width, dtype=float), np.arange(K.height, dtype=float))
    dirs_c = np.stack([(u - K.cx) / K.fx, (v - K.cy) / K.fy, np.ones_like(u)], axis=-1).reshape(-1, 3)
    R, t = world_T_camera[:3, :3], world_T_camera[:3, 3]
    dirs = dirs_c @ R.T
    depth = np.full(len(dirs), np.inf)
    img = np.empty((len(dirs), 3), np.uint8)
    img[:] = background
    for s in solids:
        Rs, ts = s.pose[:3, :3], s.pose[:3, 3]
        o = (t - ts) @ Rs  # ray origin and directions in the solid's frame
        d = dirs @ Rs
        if s.kind == "sphere":
            r = s.size[0]
            b = d @ o
            a = np.einsum("ij,ij->i", d, d)
            disc = b * b - a * (o @ o - r * r)
            hit = disc >= 0
            tt = np.where(hit, (-b - np.sqrt(np.maximum(disc, 0))) / a, np.inf)
        elif s.kind == "box":
            half = 0.5 * np.asarray(s.size)
            with np.errstate(divide="ignore", invalid="ignore"):
                t1 = (-half - o) / d
                t2 = (half - o) / d
            tn = np.nanmax(np.minimum(t1, t2), axis=1)
            tf = np.nanmin(np.maximum(t1, t2), axis=1)
            tt = np.where((tn <= tf) & (tf > 0), tn, np.inf)
        else:
            r, length = s.size
            a = d[:, 0] ** 2 + d[:, 1] ** 2
            b = d[:, 0] * o[0] + d[:, 1] * o[1]
            c = o[0] ** 2 + o[1] ** 2 - r * r
            disc = b * b - a * c
            with np.errstate(divide="ignore", invalid="ignore"):
                ts_ = (-b - np.sqrt(np.maximum(disc, 0))) / a
                z = o[2] + ts_ * d[:, 2]
                side = np.where((disc >= 0) & (np.abs(z) <= length / 2), ts_, np.inf)
                caps = []
                for zc in (-length / 2, length / 2):
                    tc = (zc - o[2]) / d[:, 2]
                    px, py = o[0] + tc * d[:, 0], o[1] + tc * d[:, 1]
                    caps.append(np.where(px * px + py * py <= r * r, tc, np.inf))
            tt = np.nanmin(np.stack([side, *caps]), axis=0)
        tt = np.where(tt > 1e-6, tt, np.inf)
        nearer = tt < depth
        depth[nearer] = tt[nearer]
        img[nearer] = s.rgb
    return img.reshape(K.height, K.width, 3)
