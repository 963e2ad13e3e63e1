"""Plain-data interfaces between the brain and the body.

``Brain.step(observation) -> (command, telemetry)`` and ``Body.step(command, dt) -> observation`` are the two functions
everything else composes: the bus bridge, the FMU and the in-process loops of the tests all pass these objects around.
They hold numpy arrays and floats only, so that neither side needs to import the other.

Frames: positions are in ``base_link`` (x forward over the table, z up, the table top is z = 0); joint angles in rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Protocol

import numpy as np

from lookreach.jsondoc import is_finite_number

HEAD_JOINTS = ("head_pan", "head_tilt")
ARM_JOINTS = tuple(f"lwr_joint_{i}" for i in range(1, 8))

# Plausibility bounds on sensed values, shared by every way in (the bus, the FMU): far beyond this robot's reach, so a
# value outside them is a broken sender, not an unusual pose.
MAX_JOINT_ABS = 4.0 * math.pi  # rad; no joint of the robot turns more than one revolution either way
MAX_POSITION_ABS = 100.0  # m; a hand or object position beyond this is nonsense
#: A colour cue's hue [deg] (OpenCV/HSV hue over the full circle), as the brain, the bus and the FMU take it.
HUE_RANGE = (0.0, 360.0)


def is_hue(value) -> bool:
    """A finite number (not a bool; see :func:`lookreach.jsondoc.is_finite_number`) within :data:`HUE_RANGE`."""
    return is_finite_number(value) and HUE_RANGE[0] <= value <= HUE_RANGE[1]


class InterfaceError(ValueError):
    """A message that does not satisfy the plain-data contract (wrong size, non-finite value, ...)."""


def _vector(name: str, value, size: int) -> np.ndarray:
    arr = np.asarray(value, dtype=float)
    if arr.shape != (size,):
        raise InterfaceError(f"{name}: expected {size} values, got shape {arr.shape}")
    if not np.isfinite(arr).all():
        raise InterfaceError(f"{name}: contains NaN or inf: {arr.tolist()}")
    return arr


@dataclass(frozen=True)
class CameraIntrinsics:
    """Pinhole intrinsics as in ``sensor_msgs/CameraInfo`` (no distortion): pixel = K @ (X/Z, Y/Z, 1)."""

    width: int
    height: int
    fx: float
    fy: float
    cx: float
    cy: float

    def __post_init__(self) -> None:
        if self.width <= 0 or self.height <= 0:
            raise InterfaceError(f"CameraIntrinsics: image size must be positive, got {self.width}x{self.height}")
        for name in ("fx", "fy", "cx", "cy"):
            if not math.isfinite(getattr(self, name)):
                raise InterfaceError(f"CameraIntrinsics.{name} is not finite")
        if self.fx <= 0 or self.fy <= 0:
            raise InterfaceError(f"CameraIntrinsics: focal lengths must be positive, got fx={self.fx}, fy={self.fy}")

    @property
    def K(self) -> np.ndarray:
        return np.array([[self.fx, 0.0, self.cx], [0.0, self.fy, self.cy], [0.0, 0.0, 1.0]])

    @property
    def horizontal_fov(self) -> float:
        """Horizontal field of view [rad]."""
        return 2.0 * math.atan(self.width / (2.0 * self.fx))


@dataclass(frozen=True)
class Observation:
    """What the robot (simulated or real) reports once per control period.

    time: sim/robot time [s]; image: H x W x 3 uint8 RGB taken with ``intrinsics``; head_q: (pan, tilt) [rad];
    arm_q: lwr_joint_1..7 [rad]; hand_pos: hand_tcp in base_link [m] (forward kinematics, i.e. proprioception).
    """

    time: float
    image: np.ndarray
    intrinsics: CameraIntrinsics
    head_q: np.ndarray
    arm_q: np.ndarray
    hand_pos: np.ndarray

    def __post_init__(self) -> None:
        if not math.isfinite(self.time):
            raise InterfaceError("Observation.time is not finite")
        img = self.image
        if img.dtype != np.uint8 or img.ndim != 3 or img.shape[2] != 3:
            raise InterfaceError(f"Observation.image: expected HxWx3 uint8, got {img.shape} {img.dtype}")
        if img.shape[:2] != (self.intrinsics.height, self.intrinsics.width):
            raise InterfaceError(
                f"Observation.image is {img.shape[1]}x{img.shape[0]} but the intrinsics say "
                f"{self.intrinsics.width}x{self.intrinsics.height}"
            )
        object.__setattr__(self, "head_q", _vector("Observation.head_q", self.head_q, 2))
        object.__setattr__(self, "arm_q", _vector("Observation.arm_q", self.arm_q, 7))
        object.__setattr__(self, "hand_pos", _vector("Observation.hand_pos", self.hand_pos, 3))


@dataclass(frozen=True)
class Command:
    """What the brain sends once per control period.

    head_velocity: (pan, tilt) joint velocities [rad/s]; hand_velocity: hand_tcp linear velocity in base_link [m/s]
    (the body turns it into joint velocities, as a real robot's Cartesian servo would).
    """

    head_velocity: np.ndarray = field(default_factory=lambda: np.zeros(2))
    hand_velocity: np.ndarray = field(default_factory=lambda: np.zeros(3))

    def __post_init__(self) -> None:
        object.__setattr__(self, "head_velocity", _vector("Command.head_velocity", self.head_velocity, 2))
        object.__setattr__(self, "hand_velocity", _vector("Command.hand_velocity", self.hand_velocity, 3))

    @staticmethod
    def zero() -> Command:
        return Command()


@dataclass(frozen=True)
class Telemetry:
    """What the brain reports about itself: node activations (sigmoided outputs), peak positions, learning gates,
    and event counters (e.g. completed saccades), which let an observer that misses messages still count events."""

    time: float = 0.0
    nodes: dict[str, float] = field(default_factory=dict)
    peaks: dict[str, tuple[float, ...]] = field(default_factory=dict)
    gates: dict[str, float] = field(default_factory=dict)
    counters: dict[str, int] = field(default_factory=dict)


class Controller(Protocol):
    """What a brain offers: anything with these two methods can sit behind the bus or inside the FMU."""

    def reset(self) -> None: ...

    def step(self, observation: Observation) -> tuple[Command, Telemetry]: ...
