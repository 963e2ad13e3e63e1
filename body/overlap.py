"""Whether two scene objects intersect: the solids a scene may not hold at once.

Each object is its own solid (sphere, vertical cylinder or box turned by its yaw about the vertical) and, if it has
one, its stand (a vertical cylinder of ``STAND_DIAMETER`` from the table top up to the object). Two objects overlap
when a solid of one reaches more than ``tolerance`` into a solid of the other; touching is allowed. Whether two
solids intersect is exact: a sphere against anything by the distance from its centre to the other solid, cylinders
and boxes by their footprints on the table (circles, and rectangles by separating axes) and their height intervals,
exact for solids with vertical sides. The depth reported is exact while a sphere's centre lies outside the other
solid; once inside, it is at least the sphere's radius (the error message's "would reach" is then a lower bound).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from body.scene import STAND_DIAMETER, SceneObject

#: Solids may touch; they overlap when one reaches more than this into another [m] (rounding in a scene file).
OVERLAP_TOLERANCE = 0.001


@dataclass(frozen=True)
class _Solid:
    kind: str  # "sphere", "cylinder" (vertical) or "box" (vertical sides, yaw about the vertical)
    x: float
    y: float
    z0: float  # bottom above the table [m]
    z1: float  # top
    r: float = 0.0  # sphere / cylinder radius
    hx: float = 0.0  # box half sizes along its own axes
    hy: float = 0.0
    yaw: float = 0.0  # [rad]


def solids(obj: SceneObject) -> list[_Solid]:
    """The object's solids: the object itself and its stand, if it has one."""
    x, y = obj.position
    z0, z1 = obj.stand, obj.stand + obj.own_height
    if obj.shape == "box":
        body = _Solid("box", x, y, z0, z1, hx=0.5 * obj.size[0], hy=0.5 * obj.size[1], yaw=math.radians(obj.yaw))
    else:
        body = _Solid(obj.shape, x, y, z0, z1, r=0.5 * obj.size[0])
    out = [body]
    if obj.stand > 0:
        out.append(_Solid("cylinder", x, y, 0.0, obj.stand, r=0.5 * STAND_DIAMETER))
    return out


def _in_box_frame(b: _Solid, x: float, y: float) -> tuple[float, float]:
    dx, dy = x - b.x, y - b.y
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    return c * dx + s * dy, -s * dx + c * dy


def _sphere_depth(s: _Solid, o: _Solid) -> float:
    """How far the sphere ``s`` reaches into ``o`` [m] (negative: the gap between them)."""
    cz = 0.5 * (s.z0 + s.z1)
    dz = max(0.0, o.z0 - cz, cz - o.z1)
    if o.kind == "sphere":
        d = math.dist((s.x, s.y, cz), (o.x, o.y, 0.5 * (o.z0 + o.z1)))
        return s.r + o.r - d
    if o.kind == "cylinder":
        dxy = max(0.0, math.hypot(s.x - o.x, s.y - o.y) - o.r)
    else:
        u, v = _in_box_frame(o, s.x, s.y)
        dxy = math.hypot(max(0.0, abs(u) - o.hx), max(0.0, abs(v) - o.hy))
    return s.r - math.hypot(dxy, dz)


def _corners(b: _Solid) -> list[tuple[float, float]]:
    c, s = math.cos(b.yaw), math.sin(b.yaw)
    return [
        (b.x + c * u - s * v, b.y + s * u + c * v)
        for u, v in ((b.hx, b.hy), (-b.hx, b.hy), (-b.hx, -b.hy), (b.hx, -b.hy))
    ]


def _footprint_depth(a: _Solid, b: _Solid) -> float:
    """How far the footprints of two solids with vertical sides reach into each other [m]."""
    if a.kind == "cylinder" and b.kind == "cylinder":
        return a.r + b.r - math.hypot(a.x - b.x, a.y - b.y)
    if a.kind == "cylinder" or b.kind == "cylinder":
        cyl, box = (a, b) if a.kind == "cylinder" else (b, a)
        u, v = _in_box_frame(box, cyl.x, cyl.y)
        outside = math.hypot(max(0.0, abs(u) - box.hx), max(0.0, abs(v) - box.hy))
        inside = min(box.hx - abs(u), box.hy - abs(v))  # > 0 if the centre lies in the rectangle
        return cyl.r - outside if outside > 0 else cyl.r + inside
    # Two rectangles: the smallest overlap of their projections on the four edge normals (separating axes).
    ca, cb = _corners(a), _corners(b)
    depth = math.inf
    for yaw in (a.yaw, a.yaw + 0.5 * math.pi, b.yaw, b.yaw + 0.5 * math.pi):
        n = (math.cos(yaw), math.sin(yaw))
        pa = [n[0] * x + n[1] * y for x, y in ca]
        pb = [n[0] * x + n[1] * y for x, y in cb]
        depth = min(depth, min(max(pa), max(pb)) - max(min(pa), min(pb)))
    return depth


def depth(a: _Solid, b: _Solid) -> float:
    """How far two solids reach into each other [m] (<= 0: apart or touching)."""
    if a.kind == "sphere":
        return _sphere_depth(a, b)
    if b.kind == "sphere":
        return _sphere_depth(b, a)
    return min(_footprint_depth(a, b), min(a.z1, b.z1) - max(a.z0, b.z0))


def overlap(a: SceneObject, b: SceneObject) -> float:
    """How far the solids of two objects reach into each other at most [m] (<= 0: they do not intersect)."""
    return max(depth(sa, sb) for sa in solids(a) for sb in solids(b))


def first_overlap(obj: SceneObject, others, tolerance: float = OVERLAP_TOLERANCE) -> tuple[SceneObject, float] | None:
    """The first of ``others`` (not ``obj`` itself, by name) that ``obj`` overlaps, with the depth; None if none."""
    for other in others:
        if other.name != obj.name:
            d = overlap(obj, other)
            if d > tolerance:
                return other, d
    return None
