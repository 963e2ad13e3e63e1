"""The drawable world: the URDF's visuals posed by the current kinematics, the floor, and the scene's objects, as
:class:`body.camera.Solid` lists for the renderer.

Static visuals (links that no joint moves: table, mast, arm column, arm base) are posed once; the moving links are
posed from Pinocchio's frame placements each frame; scene objects are rebuilt only when the scene changes.
"""

from __future__ import annotations

import math

import numpy as np
import pinocchio as pin

from body import model as M
from body.camera import Solid
from body.kinematics import Kinematics
from body.scene import STAND_DIAMETER, STAND_RGB, Scene, SceneObject

FLOOR_Z = -0.75
HEAD_LINKS = ("head_pan_link", "head_tilt_link", "camera_link")
FLOOR_RGB = (92, 90, 88)


def _layer(pose: np.ndarray, kind: str, size) -> int:
    """0 if the solid lies entirely below the table plane (drawn before the table top), else 2."""
    if kind == "sphere":
        top = pose[2, 3] + size[0]
    else:
        if kind == "box":
            half = 0.5 * np.asarray(size)
        else:
            half = np.array([size[0], size[0], 0.5 * size[1]])
        top = pose[2, 3] + float(np.abs(pose[2, :3]) @ half)
    return 0 if top <= 1e-9 else 2


def object_solids(obj: SceneObject) -> list[Solid]:
    """A scene object as solids: its stand (if any) and itself."""
    solids = [object_solid(obj)]
    if obj.stand > 0:
        pose = np.eye(4)
        pose[:3, 3] = (obj.position[0], obj.position[1], 0.5 * obj.stand)
        solids.insert(0, Solid("cylinder", pose, (0.5 * STAND_DIAMETER, obj.stand), STAND_RGB))
    return solids


def object_solid(obj: SceneObject) -> Solid:
    """A scene object as a solid standing on the table top or on its stand."""
    pose = np.eye(4)
    pose[:3, 3] = obj.centre
    if obj.shape == "sphere":
        return Solid("sphere", pose, (0.5 * obj.size[0],), obj.colour)
    if obj.shape == "cylinder":
        return Solid("cylinder", pose, (0.5 * obj.size[0], obj.size[1]), obj.colour)
    c, s = math.cos(math.radians(obj.yaw)), math.sin(math.radians(obj.yaw))
    pose[:2, :2] = [[c, -s], [s, c]]
    return Solid("box", pose, tuple(obj.size), obj.colour)


class World:
    """Builds the solids of robot + table + objects for a camera frame."""

    def __init__(self, kinematics: Kinematics, scene: Scene) -> None:
        self.kin = kinematics
        self.scene = scene
        m = kinematics.model
        moving_links = set()
        for fid in range(m.nframes):
            f = m.frames[fid]
            if f.parentJoint > 0:
                moving_links.add(f.name)
        self.static: list[Solid] = []
        self.moving: list[tuple[int, np.ndarray, str, tuple, tuple]] = []  # (frame id, origin, kind, size, rgb)
        self.head: list[tuple[int, np.ndarray, str, tuple, tuple]] = []  # the camera's own housing
        data = m.createData()
        pin.framesForwardKinematics(m, data, pin.neutral(m))
        for v in M.urdf_visuals():
            fid = m.getFrameId(v.link)
            if fid >= m.nframes:
                raise ValueError(f"URDF link {v.link!r} has no Pinocchio frame")
            if v.link in HEAD_LINKS:
                self.head.append((fid, v.origin, v.kind, v.size, v.rgb))
                continue
            if v.link in moving_links:
                self.moving.append((fid, v.origin, v.kind, v.size, v.rgb))
                continue
            pose = data.oMf[fid].homogeneous @ v.origin
            if v.link == "table" and v.kind == "box" and v.size[0] > 0.5:
                layer = 1
            else:
                layer = _layer(pose, v.kind, v.size)
            self.static.append(Solid(v.kind, pose, v.size, v.rgb, layer))
        floor = np.eye(4)
        floor[:3, 3] = (0.5, 0.0, FLOOR_Z - 0.01)
        # The floor goes first of all (layer -1): everything else stands on it.
        self.static.insert(0, Solid("box", floor, (8.0, 8.0, 0.02), FLOOR_RGB, -1))
        self._objects_version = -1
        self._objects: list[Solid] = []

    def objects(self) -> list[Solid]:
        if self.scene.version != self._objects_version:
            self._objects = [s for o in self.scene.objects for s in object_solids(o)]
            self._objects_version = self.scene.version
        return self._objects

    def robot(self, with_head: bool = False) -> list[Solid]:
        """Solids of the moving links at the kinematics' current configuration (the head's own housing only if
        ``with_head``: the camera sits inside it)."""
        oMf = self.kin.data.oMf
        parts = self.moving + self.head if with_head else self.moving
        return [Solid(kind, oMf[fid].homogeneous @ origin, size, rgb) for fid, origin, kind, size, rgb in parts]

    def solids(self, with_head: bool = False) -> list[Solid]:
        """Everything to draw; ``with_head=True`` for views from outside the robot (the overview)."""
        return self.static + self.objects() + self.robot(with_head)
