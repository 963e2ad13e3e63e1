"""A deterministic scripted controller for the bus tests: it drives the hand towards a sequence of targets and sweeps
the head, with seeded jitter (so trajectories depend on the seed), and it offers the optional hooks of the bus."""

from __future__ import annotations

import json

import numpy as np

from lookreach.interfaces import Command, Observation, Telemetry

# Targets in the table plane: the paper's hand moves at constant height (vz = 0, the body holds the height).
TARGETS = np.array([[0.6, 0.2], [0.45, -0.25], [0.7, 0.0]])


class ScriptedController:
    def __init__(self, seed: int = 0, gain: float = 2.0, jitter: float = 1e-3) -> None:
        self.seed = seed
        self.gain = gain
        self.jitter = jitter
        self.mode = "idle"
        self.maps = {"w": [1.0, 2.0]}
        self.reset()

    def reset(self) -> None:
        self._rng = np.random.default_rng(self.seed)
        self.steps = 0

    def step(self, observation: Observation) -> tuple[Command, Telemetry]:
        self.steps += 1
        target = TARGETS[int(observation.time / 0.5) % len(TARGETS)]
        planar = np.clip(self.gain * (target - observation.hand_pos[:2]), -0.3, 0.3)
        planar += self._rng.normal(0, self.jitter, 2)
        hand_v = np.array([planar[0], planar[1], 0.0])
        head_v = np.array([0.5 * np.sin(2 * np.pi * observation.time), 0.2 * np.cos(2 * np.pi * observation.time)])
        mean = float(observation.image.mean()) / 255.0
        tel = Telemetry(
            time=observation.time,
            nodes={"reach.intention": 1.0, "image.mean": mean},
            peaks={"target": tuple(float(v) for v in target)},
            gates={"learn": 1.0 if self.mode == "learn" else 0.0},
        )
        return Command(head_v, hand_v), tel

    def set_mode(self, mode: str) -> None:
        self.mode = mode

    def save_maps(self, path: str) -> dict:
        with open(path, "w") as f:
            json.dump(self.maps, f)
        return {"entries": len(self.maps)}

    def load_maps(self, path: str) -> dict:
        with open(path) as f:
            self.maps = json.load(f)
        return {"entries": len(self.maps)}
