"""CAREN, the simulated robot: URDF, Pinocchio kinematics, Exudyn multibody simulation, camera, scenes.

Public API::

    from body import Body, BodyConfig, Scene, SceneObject, load_scene
    body = Body(BodyConfig(), scene=load_scene("three"))
    obs = body.reset()
    obs = body.step(command, dt=0.01)

The names are imported lazily (PEP 562), so ``import body.cli`` stays light: Pinocchio and Exudyn load on first use.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

__all__ = ["Body", "BodyConfig", "Scene", "SceneObject", "SceneError", "load_scene", "Kinematics"]

_WHERE = {
    "Body": "body.robot",
    "BodyConfig": "body.robot",
    "Scene": "body.scene",
    "SceneObject": "body.scene",
    "SceneError": "body.scene",
    "load_scene": "body.scene",
    "Kinematics": "body.kinematics",
}

if TYPE_CHECKING:
    from body.kinematics import Kinematics
    from body.robot import Body, BodyConfig
    from body.scene import Scene, SceneError, SceneObject, load_scene


def __getattr__(name: str):
    if name in _WHERE:
        return getattr(importlib.import_module(_WHERE[name]), name)
    raise AttributeError(f"module 'body' has no attribute {name!r}")
