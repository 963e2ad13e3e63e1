"""The brain as a controller: one DNF architecture, one simulator, stepped once per observation.

``Brain.step(observation) -> (command, telemetry)`` is all the bus node and the FMU call. The architecture is built
from the paper's modules into one network: looking (brain.looking), reaching and behavioural organisation
(brain.reaching). Modes switch the organisation's task inputs (the paper switches between its two networks by hand).
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass, field, replace
from pathlib import Path

import numpy as np

from brain.dnf import Architecture, Simulator
from brain.looking import LookingParams, LookingSystem, add_looking
from brain.maps import MapsError, load_maps, save_maps
from brain.reaching import (
    GRID_SPACING_RANGE,
    HeadingDynamics,
    Obstacle,
    OrganisationParams,
    ReachingParams,
    ReachingSystem,
    add_organisation,
    add_reaching,
    grid_goals,
)
from brain.reaching.sequencing import (
    SequencingParams,
    add_sequencing,
    at_home,
    homing_velocity,
    landed_elsewhere,
    store_centre,
)
from brain.reaching.system import noise_generator
from lookreach import jsondoc
from lookreach.argtypes import MAX_SEED
from lookreach.interfaces import Command, Observation, Telemetry, is_hue
from lookreach.runtime import limit_threads

#: The looking modes.
MODES = ("idle", "look")
#: Every task of the brain: the looking modes and the two networks of the paper's Fig. 4, in the order the FMU's
#: integer ``mode`` variable enumerates them (fmu/variables.py); the bus takes ``Brain.modes``.
ALL_MODES = MODES + ("learn", "reach")


@dataclass(frozen=True)
class BrainConfig:
    """dt: the simulator step [s] (one per control period); seed: the noise seed.

    latency: motor latency in control periods, 0 or 1. With 1 (the default) the command that answers observation k is
    the one the fields produced from observation k-1, as in a nervous system (and a real robot's controller) where
    sensing, computing and acting take time. A host that knows it can send the answer first and integrate the
    observation while the body moves (``Brain.next_command``; the bus node does): brain and body then run side by
    side instead of one after the other.
    """

    dt: float = 0.01
    seed: int = 0
    latency: int = 1
    looking: LookingParams = field(default_factory=LookingParams)
    reaching: ReachingParams = field(default_factory=ReachingParams)
    organisation: OrganisationParams = field(default_factory=OrganisationParams)
    sequencing: SequencingParams = field(default_factory=SequencingParams)
    learn_grid: float = 0.10  # spacing of the learning goals over the workspace [m] (brain.reaching.goals)


class Brain:
    """The paper's architecture as a :class:`lookreach.interfaces.Controller` (``modes`` lists its tasks)."""

    modes = ALL_MODES

    def __init__(self, config: BrainConfig = BrainConfig()):
        if not (math.isfinite(config.dt) and config.dt > 0):
            raise ValueError(f"BrainConfig.dt must be positive, got {config.dt}")
        if config.latency not in (0, 1):
            raise ValueError(f"BrainConfig.latency must be 0 or 1 control periods, got {config.latency!r}")
        if (
            isinstance(config.seed, bool)
            or not isinstance(config.seed, numbers.Integral)
            or not 0 <= config.seed <= MAX_SEED
        ):
            raise ValueError(
                f"BrainConfig.seed must be an integer in 0..{MAX_SEED}, got {jsondoc.shorten(config.seed)}"
            )
        if not jsondoc.is_finite_number(config.learn_grid):
            raise ValueError(f"BrainConfig.learn_grid must be a number [m], got {jsondoc.shorten(config.learn_grid)}")
        low, high = GRID_SPACING_RANGE
        if not low <= config.learn_grid <= high:  # NaN too; a tiny spacing would mean millions of goals
            raise ValueError(f"BrainConfig.learn_grid must be in [{low:g}, {high:g}] m, got {config.learn_grid}")
        self.config = config
        limit_threads()
        arch = Architecture()
        add_looking(arch, config.looking)
        add_organisation(arch, config.organisation)
        add_reaching(arch, config.reaching)
        add_sequencing(arch, config.sequencing)
        self.network = arch.build(dt=config.dt)
        self.sim = Simulator(self.network, seed=config.seed)
        self.looking = LookingSystem(self.sim, config.looking)
        self.reaching = ReachingSystem(self.sim, config.reaching, config.looking)
        self.reaching.set_goals(grid_goals(config.learn_grid))
        self.mode = "idle"
        self.cue: float | None = None
        self._pending = Command.zero()  # latency 1: the answer to the next observation
        # In a sequence the hand returns home after each reach by the arm's heading dynamics (its own phi).
        self._return = HeadingDynamics(config.reaching.arm, rng=noise_generator(config.seed, 2))
        self._hand_home: np.ndarray | None = None
        self.set_mode("idle")

    # -- tasks -----------------------------------------------------------------------------------------------------

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        """``idle`` (hold still), ``look`` (saccade to salient objects, of hue ``cue_hue`` if given), ``learn``
        (the look-and-learn network of Fig. 4b over the learning goals; the cue is the hand's colour) or ``reach``
        (the reach network of Fig. 4a: look at an object of hue ``cue_hue``, then reach for it)."""
        if mode not in ALL_MODES:
            raise ValueError(f"unknown brain mode {mode!r} (known: {', '.join(ALL_MODES)})")
        if cue_hue is not None and not is_hue(cue_hue):
            # checked before anything changes; the FMU's cue_hue has the same range
            raise ValueError(f"cue_hue must be a hue in 0..360 deg or None, got {jsondoc.shorten(cue_hue)}")
        self.mode = mode
        self.cue = cue_hue
        self._hand_home = None  # a sequence takes its hand home from its first observation
        sequence = self.in_sequence
        self.sim.set_input("seq_on", 1.0 if sequence else 0.0)
        if mode == "learn":
            # The hand is small in the retina (a weak colour input): its hue is cued more strongly than an object's.
            self.looking.set_cue(self.config.reaching.hand_hue_deg)
            self.sim.set_input("colour_cue", self.config.reaching.hand_cue_gain * self.sim.output("colour_cue"))
        elif sequence:
            # Reaching for "anything" means anything but the own hand: every hue except the hand's. The memory of
            # reached colours (brain.reaching.sequencing) takes the place of the looking system's inhibition of
            # return, so that a sequence of reaches goes from object to object (the paper's Fig. 9).
            # A narrow exclusion (reaching.hand_exclusion): objects of hues near the hand's keep most of their cue.
            self.looking.set_cue(self.config.reaching.hand_hue_deg, width=self.config.reaching.hand_exclusion)
            self.sim.set_input("colour_cue", 1.0 - self.sim.output("colour_cue"))
            self.sim.set_input("ior_on", 0.0)
        else:
            self.looking.set_cue(cue_hue)
        # Which saccades teach the gain map: those to an object of the cue's colour (look, cued reach). Not those to
        # the own hand (learn): the map was calibrated on objects, and in the learning acts' adaptation windows the
        # hand's measured error grew while the fixation correction turned the head (e -0.4 -> -1.35 cells with
        # 0.016 rad of correction), so 35 acts took the saccades from the start posture to the nine arc objects from
        # a median error of 0.54 to 3.0 cells (in process, the demo's learn-look map). Not those of a sequence: the
        # error after a saccade is the percept nearest the fovea, which among several objects may be another one.
        self.looking.adapting = not (mode == "learn" or sequence)
        self.looking.fovea_fallback = self.config.sequencing.selection_radius if sequence else None
        self.looking.hue_share = sequence
        # The tasks of Fig. 4 read where the gaze rests (the gaze field feeds the map): a fixation correction after
        # each saccade centres the gaze on the target. Free looking (look) goes on to the next saccade instead.
        self.sim.set_input("centre_on", 1.0 if mode in ("learn", "reach") else 0.0)
        if mode in ("learn", "reach"):
            self.sim.set_input("fovea_on", 0.0)  # one cued thing: select it even where the gaze already is
        self.looking.set_active(mode == "look")
        self.reaching.set_task(mode if mode in ("learn", "reach") else None)

    @property
    def stalled(self) -> str | None:
        """A learning act that has run longer than ``ReachingParams.act_stall_s``, in words (else None): the bus node
        warns of it in its diagnostics. The brain goes on; the act may still end."""
        return self.reaching.stalled() if self.mode == "learn" else None

    @property
    def in_sequence(self) -> bool:
        """Reaching without a colour cue: the brain chooses one object after the other (brain.reaching.sequencing)."""
        return self.mode == "reach" and self.cue is None

    def set_learning_goals(self, goals) -> None:
        """Replace the learning goals [(x, y) m] (default: the grid of ``BrainConfig.learn_grid``), from the first."""
        self.reaching.set_goals(goals)

    def set_obstacles(self, obstacles) -> None:
        """Obstacles for the arm's heading dynamics: (x, y[, radius]) [m] in the table plane (given, not perceived:
        the experiment declares them, like a known fixture). All are checked before any is set: a non-finite value
        or a radius <= 0 raises ValueError and leaves the obstacles as they were."""
        if not isinstance(obstacles, (list, tuple)):
            raise ValueError(f"obstacles: expected a list of [x, y, radius] [m], got {jsondoc.shorten(obstacles)}")
        new = []
        for i, o in enumerate(obstacles):  # one check for Obstacles and plain lists alike
            values = (
                [o.x, o.y, o.radius] if isinstance(o, Obstacle) else list(o) if isinstance(o, (list, tuple)) else []
            )
            numbers_ok = len(values) in (2, 3) and all(jsondoc.is_finite_number(v) for v in values)
            if not numbers_ok or (len(values) == 3 and values[2] <= 0):
                raise ValueError(
                    f"obstacle {i}: expected [x, y] or [x, y, radius] in m, finite, a radius > 0, got "
                    f"{jsondoc.shorten(o)}"
                )
            new.append(Obstacle(*map(float, values)))
        self.reaching.obstacles = new

    @property
    def obstacles(self) -> list[tuple[float, float, float]]:
        """The declared obstacles as (x, y, radius) [m]."""
        return [(ob.x, ob.y, ob.radius) for ob in self.reaching.obstacles]

    def reset(self) -> None:
        """Fields back to rest; learned maps are kept."""
        self.sim.reset()
        self.looking.reset()
        self.reaching.reset()
        self._return.phi = self._return.speed = 0.0
        self._pending = Command.zero()
        self.set_mode(self.mode, self.cue)

    def snapshot(self) -> dict:
        """A deep copy of the whole mutable state (fields, nodes, noise generator, learned maps, looking read-outs)."""
        return {
            "sim": self.sim.snapshot(),
            "looking": self.looking.snapshot(),
            "reaching": self.reaching.snapshot(),
            "mode": (self.mode, self.cue),
            "pending": self._pending,
            "hand_home": None if self._hand_home is None else self._hand_home.copy(),
            "return_phi": self._return.phi,
            "return_speed": self._return.speed,
            "return_rng": self._return.rng.bit_generator.state,
        }

    def restore(self, state: dict) -> None:
        """Return to a state taken by :meth:`snapshot` (same brain configuration)."""
        self.set_mode(*state["mode"])
        self.sim.restore(state["sim"])
        self.looking.restore(state["looking"])
        self.reaching.restore(state["reaching"])
        self._pending = state["pending"]  # a Command is immutable: no copy needed
        home = state.get("hand_home")
        self._hand_home = None if home is None else np.array(home, float)
        self._return.phi = state.get("return_phi", 0.0)
        self._return.speed = state.get("return_speed", 0.0)
        if "return_rng" in state:
            self._return.rng.bit_generator.state = state["return_rng"]

    # -- stepping --------------------------------------------------------------------------------------------------

    @property
    def next_command(self) -> Command | None:
        """With latency 1: the command the next :meth:`step` returns, whatever its observation (None with latency 0,
        where the answer depends on the observation)."""
        return self._pending if self.config.latency else None

    def step(self, obs: Observation) -> tuple[Command, Telemetry]:
        """Integrate ``obs`` over one period; return the answer to it (latency 1: the command of the last period) and
        the telemetry of the fields after it."""
        command, telemetry = self._integrate(obs)
        if self.config.latency:
            command, self._pending = self._pending, command
        return command, telemetry

    def _integrate(self, obs: Observation) -> tuple[Command, Telemetry]:
        reaching = self.reaching
        if reaching.task is not None:  # the organisation's "move head" intention drives the looking system
            self.sim.set_input("look_task", reaching.look_drive())
        self.looking.before_step(obs.image, obs.head_q, obs.intrinsics)
        reaching.before_step(obs.head_q, obs.hand_pos)
        sequence = self.in_sequence
        if sequence:
            if self._hand_home is None:
                home = self.config.sequencing.home_hand
                self._hand_home = np.array(obs.hand_pos[:2] if home is None else home, float)
            home_now = at_home(self.config.sequencing, obs.head_q, obs.hand_pos, self._hand_home)
            self.sim.set_input("seq.at_home", 1.0 if home_now else 0.0)
            radius = self.config.sequencing.selection_radius
            self.sim.set_gauss("seq.fovea", center=store_centre(self.looking.error, self.looking.centre, radius))
            self.sim.set_input("seq.missed", 1.0 if landed_elsewhere(self.looking.error, radius) else 0.0)
        self.sim.step()
        head = self.looking.after_step()
        hand = reaching.after_step(obs.hand_pos)
        if sequence:  # head and hand go home (survey, search): the hand out of the camera's view of the table
            drive = self.sim.node("seq.survey") + self.sim.node("seq.search")
            head = head + homing_velocity(self.config.sequencing, obs.head_q, drive)
            hand = hand + self._return.step(self.sim.dt, obs.hand_pos[:2], self._hand_home, drive, reaching.obstacles)
        elif self._return.speed:  # a sequence left while its hand went home: that movement comes to rest, no jump
            hand = hand + self._return.step(self.sim.dt, obs.hand_pos[:2], None, 0.0)
        nodes, peaks, counters = self.looking.telemetry()
        r_nodes, r_peaks, r_counters = reaching.telemetry()
        nodes.update(r_nodes)
        nodes.update({n: self.sim.node(n) for n in ("seq.store", "seq.survey", "seq.search", "seq.clear")})
        peaks.update(r_peaks)
        counters.update(r_counters)
        peaks["head_q"] = tuple(map(float, obs.head_q))  # what the brain saw: lets an observer pair events and pose
        peaks["hand_pos"] = tuple(map(float, obs.hand_pos))
        gates = {"look.adapt": nodes["look.adapt"], "reach.c_learn": nodes["org.learn_window"]}
        # Copies: with latency the command outlives this step, and the read-outs' buffers do not.
        command = Command(head_velocity=np.array(head, dtype=float), hand_velocity=hand.copy())
        return command, Telemetry(obs.time, nodes, peaks, gates, counters)

    # -- learned maps ----------------------------------------------------------------------------------------------

    def maps(self) -> dict[str, np.ndarray]:
        return {"gain_map": self.looking.gain.W.copy(), "reach_map": self.sim.weights("reach.map").copy()}

    def _reach_code(self) -> dict:
        """What a reach map's meaning depends on, as the maps file records it: both fields' axes and the gaze input's
        widths (a map read out with other widths mixes its nodes differently from how it learned them)."""
        rp = self.config.reaching
        return {
            "gaze_axes": _axes_meta(self.reaching.gaze_axes),
            "gaze_code": {
                "sigma": [float(v) for v in rp.gaze_sigma],
                "sigma_tilt": float(rp.gaze_sigma_tilt),
                "pan_sigma_exponent": float(rp.gaze_pan_sigma_exponent),
            },
            "hand_axes": _axes_meta((rp.hand_x, rp.hand_y)),
        }

    def save_maps(self, path: str | Path) -> Path:
        """Write the learned maps atomically (see :mod:`brain.maps`)."""
        if self.looking.intrinsics is None:
            raise MapsError("nothing learned yet: the brain has not seen a camera image")
        return save_maps(path, self.maps(), self.maps_meta())

    def maps_meta(self) -> dict:
        """What a maps file records of the architecture its maps were learned with (checked by :meth:`load_maps`)."""
        lp, rp = self.config.looking, self.config.reaching
        naive = self.looking.gain.naive  # None until the first camera image sets the intrinsics
        return {
            "looking": {"retina": list(lp.retina.shape), "naive_gains": None if naive is None else list(naive)},
            "reaching": {
                "axes": ["pan", "tilt", "x_hand", "y_hand"],
                **self._reach_code(),
                "tau_learn": rp.tau_learn,
                "learning_acts": self.reaching.learning_acts,
            },
        }

    def load_maps(self, path: str | Path, reach: bool = True) -> None:
        """Load maps written by :meth:`save_maps` (a gain-map-only file leaves the reach map as it is); a missing,
        corrupted or mismatched file raises MapsError. ``reach=False`` takes the gain map alone and ignores a reach
        map in the file (``lookreach learn --gains``: learning starts from the learned saccades, not from another
        run's reach map, which may even have been learned over other axes)."""
        maps, meta = load_maps(path, expect={"gain_map": self.looking.gain.W.shape})
        looking = meta.get("looking")
        retina = list(self.config.looking.retina.shape)
        if not isinstance(looking, dict) or looking.get("retina") != retina:
            got = looking.get("retina") if isinstance(looking, dict) else looking
            raise MapsError(f"{path}: gain map learned on retina {jsondoc.shorten(got)}, this brain's: {retina}")
        if not reach:
            maps.pop("reach_map", None)
        if "reach_map" in maps:
            need = tuple(self.sim.weights("reach.map").shape)
            if tuple(maps["reach_map"].shape) != need:
                raise MapsError(
                    f"{path}: map 'reach_map' has shape {maps['reach_map'].shape}, this architecture needs {need}"
                )
            learned = meta.get("reaching", {})
            if not isinstance(learned, dict):
                raise MapsError(f"{path}: the reach map's metadata 'reaching' is not a JSON object")
            for key, ours in self._reach_code().items():
                if key not in learned:  # what the map means cannot be checked: not a map of this architecture
                    raise MapsError(f"{path}: the reach map's metadata lacks '{key}' (reaching: {sorted(learned)})")
                if learned[key] != ours:
                    raise MapsError(
                        f"{path}: reach map learned with {key.replace('_', ' ')} {learned[key]}, this brain's: {ours}"
                    )
        self.looking.load_gain_map(maps["gain_map"])
        if "reach_map" in maps:
            self.sim.set_weights("reach.map", maps["reach_map"])


def _axes_meta(axes) -> list[list[float]]:
    """Rate-code axes as the maps file records them: [[low, high, cells], ...] (a log axis adds "log")."""
    return [a.meta() for a in axes]


def make_brain(
    seed: int = 0,
    mode: str = "idle",
    cue_hue: float | None = None,
    maps: str | None = None,
    gains: str | None = None,
    grid: float = 0.10,
    goals: list | None = None,
    obstacles: list | None = None,
    act_stall_s: float | None = None,
) -> Brain:
    """Factory for the bus's controller registry (``lookreach brain --controller dnf --option mode=look``);
    ``grid`` / ``goals`` set the learning goals, ``obstacles`` [[x, y, r], ...] the arm's obstacles; ``maps`` loads a
    maps file, ``gains`` only the gain map of one; ``act_stall_s`` is ``ReachingParams.act_stall_s``."""
    for option, value in (("maps", maps), ("gains", gains)):
        if value is not None and not isinstance(value, str):
            raise ValueError(f"{option}: expected a file path, got {jsondoc.shorten(value)}")
    config = BrainConfig(seed=seed, learn_grid=grid)
    if act_stall_s is not None:  # checked by the reaching system, as any ReachingParams value
        config = replace(config, reaching=replace(config.reaching, act_stall_s=act_stall_s))
    brain = Brain(config)
    if goals is not None:
        brain.set_learning_goals(goals)
    if obstacles is not None:
        brain.set_obstacles(obstacles)
    brain.set_mode(mode, cue_hue)
    if gains:
        brain.load_maps(gains, reach=False)
    if maps:
        brain.load_maps(maps)
    return brain
