"""A kinematic stand-in for body.Body with the same API, for bus tests that must not depend on the physics.

The head integrates its velocity command, the hand integrates its Cartesian velocity, both clamped to limits; the
image is a flat table with one coloured square per object and one for the hand; proprioception carries seeded noise,
so runs with equal seeds are identical and runs with different seeds are not.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from lookreach.interfaces import CameraIntrinsics, Command, Observation

HEAD_LIMITS = np.array([[-2.9, 2.9], [-1.2, 1.2]])
HAND_BOX = np.array([[0.2, 0.9], [-0.6, 0.6], [0.02, 0.6]])


@dataclass(frozen=True)
class StandinConfig:
    dt: float = 0.01
    seed: int = 0
    width: int = 320
    height: int = 240
    noise: float = 1e-4


@dataclass
class StandinObject:
    name: str = ""
    x: float = 0.5
    y: float = 0.0
    color: str = "red"


class StandinScene:
    object_type = StandinObject

    def __init__(self) -> None:
        self.objects: dict[str, StandinObject] = {}

    def add(self, obj: StandinObject) -> str:
        name = obj.name or f"object{len(self.objects)}"
        if name in self.objects:
            raise ValueError(f"an object named {name!r} exists")
        obj.name = name
        self.objects[name] = obj
        return name

    def move(self, name: str, x: float, y: float) -> None:
        obj = self.objects[name]
        obj.x, obj.y = float(x), float(y)

    def remove(self, name: str) -> None:
        del self.objects[name]


class StandinBody:
    def __init__(self, config: StandinConfig = StandinConfig(), scene: StandinScene | None = None) -> None:
        self.config = config
        self.scene = scene or StandinScene()
        w, h = config.width, config.height
        self.intrinsics = CameraIntrinsics(
            w, h, w / 2 / np.tan(np.radians(30)), w / 2 / np.tan(np.radians(30)), w / 2, h / 2
        )
        self.rejected: dict[str, int] = {}
        self._table = np.full((h, w, 3), 90, dtype=np.uint8)
        self.reset()

    def reset(self) -> Observation:
        self._rng = np.random.default_rng(self.config.seed)
        self.time = 0.0
        self.steps = 0
        self.head_q = np.zeros(2)
        self.hand = np.array([0.5, 0.0, 0.2])
        return self.observe()

    def step(self, command: Command, dt: float) -> Observation:
        head = self.head_q + command.head_velocity * dt
        hand = self.hand + command.hand_velocity * dt
        clamped_head = np.clip(head, HEAD_LIMITS[:, 0], HEAD_LIMITS[:, 1])
        clamped_hand = np.clip(hand, HAND_BOX[:, 0], HAND_BOX[:, 1])
        if np.any(clamped_head != head) or np.any(clamped_hand != hand):
            self.rejected["clamped"] = self.rejected.get("clamped", 0) + 1
        self.head_q, self.hand = clamped_head, clamped_hand
        self.steps += 1
        self.time = self.steps * dt  # from the step count, so that time carries no accumulated rounding
        return self.observe()

    def arm_q(self) -> np.ndarray:
        x, y, z = self.hand
        r = np.hypot(x, y)
        return np.array([np.arctan2(y, x), 0.6 - r, 0.0, 1.2 - z, 0.0, 0.3, 0.0])

    def observe(self, render: bool = True) -> Observation:
        image = self._table.copy() if render else np.zeros_like(self._table)
        if render:
            for obj in self.scene.objects.values():
                self._square(image, obj.x, obj.y, (200, 30, 30))
            self._square(image, self.hand[0], self.hand[1], (30, 30, 200))
        noise = self._rng.normal(0.0, self.config.noise, 3)
        return Observation(self.time, image, self.intrinsics, self.head_q.copy(), self.arm_q(), self.hand + noise)

    def _square(self, image: np.ndarray, x: float, y: float, rgb) -> None:
        h, w, _ = image.shape
        u = int(w / 2 - (y - self.head_q[0]) * 300)
        v = int(h / 2 - (x - 0.5 - self.head_q[1]) * 300)
        image[max(v - 4, 0) : max(v + 4, 0), max(u - 4, 0) : max(u + 4, 0)] = rgb


def make_body(scene: str | None = None, seed: int = 0) -> StandinBody:
    body = StandinBody(StandinConfig(seed=seed))
    if scene == "three":
        for i, (x, y) in enumerate([(0.5, -0.2), (0.6, 0.0), (0.5, 0.2)]):
            body.scene.add(StandinObject(f"obj{i}", x, y, "red"))
    return body
