"""The brain as a controller: one DNF architecture, one simulator, stepped once per observation.

``Brain.step(observation) -> (command, telemetry)`` is all the bus node and the FMU call. The architecture is built
from the paper's modules (looking now; reaching and behavioural organisation build on it) into one network.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from brain.dnf import Architecture, Simulator
from brain.looking import LookingParams, LookingSystem, add_looking
from brain.maps import MapsError, load_maps, save_maps
from lookreach.interfaces import Command, Observation, Telemetry
from lookreach.runtime import limit_blas_threads

MODES = ("idle", "look")


@dataclass(frozen=True)
class BrainConfig:
    """dt: the simulator step [s] (one per control period); seed: the noise seed."""

    dt: float = 0.01
    seed: int = 0
    looking: LookingParams = field(default_factory=LookingParams)


class Brain:
    """The paper's architecture as a :class:`lookreach.interfaces.Controller` (``modes`` lists its tasks)."""

    modes = MODES

    def __init__(self, config: BrainConfig = BrainConfig()):
        if not (math.isfinite(config.dt) and config.dt > 0):
            raise ValueError(f"BrainConfig.dt must be positive, got {config.dt}")
        self.config = config
        limit_blas_threads()
        arch = Architecture()
        add_looking(arch, config.looking)
        self.network = arch.build(dt=config.dt)
        self.sim = Simulator(self.network, seed=config.seed)
        self.looking = LookingSystem(self.sim, config.looking)
        self.mode = "idle"
        self.cue: float | None = None
        self.set_mode("idle")

    # -- tasks -----------------------------------------------------------------------------------------------------

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        """``idle`` (hold still) or ``look`` (saccade to salient objects, of hue ``cue_hue`` if given)."""
        if mode not in MODES:
            raise ValueError(f"unknown brain mode {mode!r} (known: {', '.join(MODES)})")
        self.mode = mode
        self.cue = cue_hue
        self.looking.set_cue(cue_hue)
        self.looking.set_active(mode == "look")

    def reset(self) -> None:
        """Fields back to rest; learned maps are kept."""
        self.sim.reset()
        self.looking.reset()

    def snapshot(self) -> dict:
        """A deep copy of the whole mutable state (fields, nodes, noise generator, learned maps, looking read-outs)."""
        return {"sim": self.sim.snapshot(), "looking": self.looking.snapshot(), "mode": (self.mode, self.cue)}

    def restore(self, state: dict) -> None:
        """Return to a state taken by :meth:`snapshot` (same brain configuration)."""
        self.set_mode(*state["mode"])
        self.sim.restore(state["sim"])
        self.looking.restore(state["looking"])

    # -- stepping --------------------------------------------------------------------------------------------------

    def step(self, obs: Observation) -> tuple[Command, Telemetry]:
        self.looking.before_step(obs.image, obs.head_q, obs.intrinsics)
        self.sim.step()
        head = self.looking.after_step()
        nodes, peaks, counters = self.looking.telemetry()
        peaks["head_q"] = tuple(map(float, obs.head_q))  # what the brain saw: lets an observer pair events and pose
        gates = {"look.adapt": nodes["look.adapt"]}
        command = Command(head_velocity=head, hand_velocity=np.zeros(3))
        return command, Telemetry(obs.time, nodes, peaks, gates, counters)

    # -- learned maps ----------------------------------------------------------------------------------------------

    def maps(self) -> dict[str, np.ndarray]:
        return {"gain_map": self.looking.gain.W.copy()}

    def save_maps(self, path: str | Path) -> Path:
        """Write the learned maps atomically (see :mod:`brain.maps`)."""
        if self.looking.intrinsics is None:
            raise MapsError("nothing learned yet: the brain has not seen a camera image")
        meta = {"looking": {"retina": list(self.config.looking.retina.shape),
                            "naive_gains": list(self.looking.gain.naive)}}
        return save_maps(path, self.maps(), meta)

    def load_maps(self, path: str | Path) -> None:
        """Load maps written by :meth:`save_maps`; a missing, corrupted or mismatched file raises MapsError."""
        maps, _ = load_maps(path, expect={"gain_map": self.looking.gain.W.shape})
        self.looking.load_gain_map(maps["gain_map"])


def make_brain(seed: int = 0, mode: str = "idle", cue_hue: float | None = None, maps: str | None = None) -> Brain:
    """Factory for the bus's controller registry (``lookreach brain --controller dnf --option mode=look``)."""
    brain = Brain(BrainConfig(seed=seed))
    brain.set_mode(mode, cue_hue)
    if maps:
        brain.load_maps(maps)
    return brain
