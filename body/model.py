"""What the URDF (``body/models/caren.urdf``) says, read once: joint and frame names, table extent, visual geometry.

The URDF is the single source of truth: Pinocchio loads it for kinematics and dynamics (``body.kinematics``), the
Exudyn tree is built from the Pinocchio model (``body.multibody``), and the renderer draws the URDF's ``<visual>``
elements (``body.camera``). This module only parses what Pinocchio does not keep (visuals and their colours) and holds
the few constants that are control choices rather than geometry.
"""

from __future__ import annotations

import math
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from functools import lru_cache
from pathlib import Path

import numpy as np

from lookreach.interfaces import ARM_JOINTS, HEAD_JOINTS

URDF_PATH = Path(__file__).resolve().parent / "models" / "caren.urdf"

BASE_FRAME = "base_link"
ARM_BASE_FRAME = "lwr_base_link"
FLANGE_FRAME = "lwr_flange"
HAND_FRAME = "hand_tcp"
CAMERA_FRAME = "camera_optical_frame"

#: The hand's tool point is kept this high above the table top [m] (the paper's "height is considered constant").
HAND_HEIGHT = 0.10

#: The workspace over the table in base_link [m]: the camera can centre every point of it and the hand reaches all of
#: it at HAND_HEIGHT, pointing down.
WORKSPACE_X = (0.40, 0.80)
WORKSPACE_Y = (-0.30, 0.30)

__all__ = [
    "ARM_JOINTS",
    "HEAD_JOINTS",
    "HAND_HEIGHT",
    "WORKSPACE_X",
    "WORKSPACE_Y",
    "Visual",
    "TableExtent",
    "urdf_visuals",
    "table_extent",
]


@dataclass(frozen=True)
class Visual:
    """One URDF ``<visual>``: ``kind`` in {box, cylinder, sphere}; ``size`` = (sx, sy, sz) for a box, (radius, length)
    for a cylinder (along its local z), (radius,) for a sphere; ``origin`` = 4x4 pose in the link frame; ``rgb`` 0..255.
    """

    link: str
    kind: str
    size: tuple[float, ...]
    origin: np.ndarray
    rgb: tuple[int, int, int]


@dataclass(frozen=True)
class TableExtent:
    """The table top (z = 0 of base_link) as an axis-aligned rectangle [m]."""

    x_min: float
    x_max: float
    y_min: float
    y_max: float

    def contains(self, x: float, y: float, margin: float = 0.0) -> bool:
        return (self.x_min + margin <= x <= self.x_max - margin) and (self.y_min + margin <= y <= self.y_max - margin)


def rpy_matrix(roll: float, pitch: float, yaw: float) -> np.ndarray:
    """URDF rpy: R = Rz(yaw) Ry(pitch) Rx(roll) (fixed-axis roll, then pitch, then yaw)."""
    cr, sr = math.cos(roll), math.sin(roll)
    cp, sp = math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    return np.array(
        [
            [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
            [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
            [-sp, cp * sr, cp * cr],
        ]
    )


def _origin(elem: ET.Element | None) -> np.ndarray:
    T = np.eye(4)
    if elem is None:
        return T
    xyz = [float(v) for v in elem.get("xyz", "0 0 0").split()]
    rpy = [float(v) for v in elem.get("rpy", "0 0 0").split()]
    T[:3, :3] = rpy_matrix(*rpy)
    T[:3, 3] = xyz
    return T


@lru_cache(maxsize=4)
def _parse(path: str) -> tuple[tuple[Visual, ...], dict[str, np.ndarray]]:
    root = ET.parse(path).getroot()
    materials = {}
    for mat in root.findall("material"):
        rgba = [float(v) for v in mat.find("color").get("rgba").split()]
        materials[mat.get("name")] = tuple(int(round(255 * c)) for c in rgba[:3])
    visuals = []
    for link in root.findall("link"):
        for vis in link.findall("visual"):
            geom = vis.find("geometry")[0]
            if geom.tag == "box":
                size = tuple(float(v) for v in geom.get("size").split())
            elif geom.tag == "cylinder":
                size = (float(geom.get("radius")), float(geom.get("length")))
            elif geom.tag == "sphere":
                size = (float(geom.get("radius")),)
            else:
                raise ValueError(f"{path}: link {link.get('name')}: unsupported visual geometry {geom.tag!r}")
            mat = vis.find("material")
            rgb = materials.get(mat.get("name"), (128, 128, 128)) if mat is not None else (128, 128, 128)
            visuals.append(Visual(link.get("name"), geom.tag, size, _origin(vis.find("origin")), rgb))
    # Fixed-joint placements are needed for the table (a fixed link that Pinocchio folds into the base).
    fixed = {
        j.find("child").get("link"): _origin(j.find("origin"))
        for j in root.findall("joint")
        if j.get("type") == "fixed" and j.find("parent").get("link") == BASE_FRAME
    }
    return tuple(visuals), fixed


def urdf_visuals(path: Path = URDF_PATH) -> tuple[Visual, ...]:
    """All ``<visual>`` elements of the URDF, with their material colours."""
    return _parse(str(path))[0]


def table_extent(path: Path = URDF_PATH) -> TableExtent:
    """The table top rectangle from the URDF's ``table`` link (its box visual; the top must be z = 0)."""
    visuals, fixed = _parse(str(path))
    top = [v for v in visuals if v.link == "table" and v.kind == "box" and v.size[0] > 0.5]
    if not top or "table" not in fixed:
        raise ValueError(f"{path}: no table top box on a link 'table' fixed to {BASE_FRAME}")
    T = fixed["table"] @ top[0].origin
    cx, cy, cz = T[:3, 3]
    sx, sy, sz = top[0].size
    if abs(cz + sz / 2) > 1e-9:
        raise ValueError(f"{path}: the table top is at z = {cz + sz / 2}, expected 0")
    return TableExtent(cx - sx / 2, cx + sx / 2, cy - sy / 2, cy + sy / 2)
