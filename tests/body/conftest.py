"""Shared fixtures of the body tests: one Pinocchio model and one Body per test module (they take ~50 ms each)."""

from __future__ import annotations

import pytest

from body.camera import intrinsics_for
from body.kinematics import Kinematics


@pytest.fixture(scope="module")
def kin() -> Kinematics:
    return Kinematics(intrinsics_for(320, 240, 60.0))


@pytest.fixture(scope="module")
def body():
    from body import Body, BodyConfig, load_scene

    return Body(BodyConfig(), scene=load_scene("three"))
