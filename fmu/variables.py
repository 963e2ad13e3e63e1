"""The FMU's variables, one table shared by the FMI 2.0 and the FMI 3.0 unit.

Each :class:`Var` is one FMI variable of the FMI 3.0 unit (arrays are single variables there); the FMI 2.0 unit has no
arrays and registers each element as a scalar named ``name[i]`` (``name[i,j,k]`` for the retina), 1-based, in row-major
order, as FMI 2.0's structured naming convention writes array elements.

The node, gate, peak and counter outputs follow the brain's telemetry: :func:`telemetry_keys` asks a Brain for the
names it reports, so outputs appear here as the Brain grows (reaching, behavioural organisation) without editing this
module.
The table is computed the same way at build time (for the model description) and when a unit is instantiated (value
references are positions in the table), from the brain code shipped inside the FMU, so the two always agree.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brain.controller import ALL_MODES, Brain, BrainConfig
from brain.looking import LookingParams
from brain.reaching import GRID_SPACING_RANGE
from lookreach.interfaces import HUE_RANGE, MAX_JOINT_ABS, MAX_POSITION_ABS, CameraIntrinsics, Observation

MODEL_NAME = "LookReachBrain"

#: The smallest internal Euler step (s), and so the smallest time constant, a unit takes.
MIN_DT = 1e-4

#: The tasks the integer ``mode`` input selects: the value is the index. Every task of the brain
#: (``brain.controller.ALL_MODES``: 0 = idle, 1 = look, then the reaching networks 2 = learn, 3 = reach); modes the
#: brain gains are appended there, so the integers of existing ones keep their meaning.
MODES: tuple[str, ...] = tuple(ALL_MODES)

#: Unit name -> (exponents of SI base units, factor), as FMI ``UnitDefinitions/BaseUnit`` writes them (no offsets).
UNITS: dict[str, tuple[dict[str, int], float]] = {
    "s": ({"s": 1}, 1.0),
    "m": ({"m": 1}, 1.0),
    "m/s": ({"m": 1, "s": -1}, 1.0),
    "rad": ({"rad": 1}, 1.0),
    "rad/s": ({"rad": 1, "s": -1}, 1.0),
    "deg": ({"rad": 1}, math.pi / 180.0),
    # Positions on the retina / in the fields, in cells: dimensionless, but naming it tells the user what to expect.
    "cell": ({}, 1.0),
}

#: Looking parameters exposed as FMU parameters: the time scales and input strengths a user tunes. Sizes (cells,
#: pooling blocks) stay fixed because they fix the shapes of the fields and of the learned gain map.
LOOKING_PARAMETERS: dict[str, tuple[str | None, str]] = {
    "tau_field": ("s", "time constant of the looking fields and fixation nodes (larger than dt)"),
    "tau_burst": ("s", "time constant of the saccadic burst nodes (opn, ebn; larger than dt)"),
    "tau_adapt": ("s", "time constant of the saccade-gain adaptation (larger than dt)"),
    "naive_gain_factor": (None, "naive saccade gains as this fraction of one retina cell's angle per cell"),
    "camera_weight": (None, "strength of the camera input to the perceptual field"),
    "cue_weight": (None, "strength of the colour cue input to the perceptual field"),
}


@dataclass(frozen=True)
class Var:
    """One FMI variable. ``type`` is the FMI 2.0 type name (Real, Integer, Boolean, String); ``shape`` () is a scalar.

    ``start`` is the start value of parameters and inputs; outputs start at zero / false (``initial="exact"``: they
    hold the values of the last communication step, and there is none before the first ``do_step``).
    """

    name: str
    type: str
    causality: str
    variability: str
    description: str
    unit: str | None = None
    shape: tuple[int, ...] = ()
    start: float | int | bool | str | None = None
    min: float | int | None = None
    max: float | int | None = None
    #: An input whose values outside [min, max] are clipped where they are used instead of rejected when they are set
    #: (the retina: 9216 values a step, and a pixel brighter than white is still an image).
    clipped: bool = False

    @property
    def size(self) -> int:
        return int(np.prod(self.shape)) if self.shape else 1

    def element_names(self) -> list[str]:
        """FMI 2.0 names of the scalar elements (``name`` itself for a scalar)."""
        if not self.shape:
            return [self.name]
        return [f"{self.name}[{','.join(str(i + 1) for i in idx)}]" for idx in np.ndindex(*self.shape)]


@dataclass(frozen=True)
class Retina:
    """The retina input: the camera image at the perceptual field's resolution, RGB, row-major (row, column, channel),
    each value in 0..1 (= 8-bit value / 255)."""

    width: int
    height: int

    @property
    def shape(self) -> tuple[int, int, int]:
        return (self.height, self.width, 3)

    def intrinsics(self, hfov: float) -> CameraIntrinsics:
        """Intrinsics of the retina image of an ideal centred pinhole camera with horizontal field of view ``hfov``
        [rad] - those of the full camera image scaled to the retina's size."""
        fx = self.width / (2.0 * math.tan(hfov / 2.0))
        return CameraIntrinsics(self.width, self.height, fx, fx, (self.width - 1) / 2.0, (self.height - 1) / 2.0)


def retina_of(config: BrainConfig = BrainConfig()) -> Retina:
    r = config.looking.retina
    return Retina(width=r.width, height=r.height)


def telemetry_keys(brain: Brain) -> tuple[tuple[str, ...], tuple[str, ...], dict[str, int], tuple[str, ...]]:
    """(node names, gate names, {peak name: length}, counter names) that ``brain`` reports, found by one step on a
    blank image that is undone afterwards (snapshot/restore), so the brain is left as it was."""
    retina = retina_of(brain.config)
    state = brain.snapshot()
    obs = Observation(
        time=0.0,
        image=np.zeros(retina.shape, np.uint8),
        intrinsics=retina.intrinsics(math.pi / 3),
        head_q=np.zeros(2),
        arm_q=np.zeros(7),
        hand_pos=np.zeros(3),
    )
    try:
        _, tel = brain.step(obs)
    finally:
        brain.restore(state)
    return tuple(tel.nodes), tuple(tel.gates), {k: len(v) for k, v in tel.peaks.items()}, tuple(tel.counters)


def counter_description(name: str) -> str:
    if name == "org.act_steps":
        return (
            "internal steps into the current learning act (0 outside learning): past ReachingParams.act_stall_s "
            "(30 s) the act has stalled"
        )
    return f"event counter {name} (e.g. saccades, learning acts, reaches done since the start)"


def peak_unit(name: str) -> str | None:
    """Unit of a telemetry peak from its name's suffix (the brain names peaks ``..._rad``, ``..._cells``, ``..._m``)."""
    for suffix, unit in (("_rad", "rad"), ("_cells", "cell"), ("_m", "m")):
        if name.endswith(suffix):
            return unit
    return None


def build_table(brain: Brain) -> tuple[Var, ...]:
    """Every variable of the unit, in value-reference order (parameters, inputs, outputs)."""
    cfg = brain.config
    retina = retina_of(cfg)
    looking = LookingParams()
    modes = ", ".join(f"{i} = {m}" for i, m in enumerate(MODES))
    v: list[Var] = [
        # FMI 3.0 needs the independent variable; the FMI 2.0 unit leaves it out (optional there, and pythonfmu's
        # FMI 2.0 model description has no place for it).
        Var("time", "Real", "independent", "continuous", "simulation time (end of the last communication step)", "s"),
        # -- parameters ------------------------------------------------------------------------------------------
        Var(
            "dt",
            "Real",
            "parameter",
            "fixed",
            "internal Euler step of every field and node; each do_step runs as "
            "many steps as fit into the time elapsed since the start (the remainder carries over)",
            "s",
            start=cfg.dt,
            min=MIN_DT,
        ),
        Var("seed", "Integer", "parameter", "fixed", "seed of the field and heading noise", start=cfg.seed, min=0),
        Var(
            "latency",
            "Integer",
            "parameter",
            "fixed",
            "motor latency in internal steps, 0 or 1: with 1 the "
            "commands after a step are those the fields produced one internal step earlier",
            start=cfg.latency,
            min=0,
            max=1,
        ),
        Var(
            "camera_hfov",
            "Real",
            "parameter",
            "fixed",
            "horizontal field of view of the camera whose image the "
            "retina input shows (sets the retina's intrinsics, hence the naive saccade gains)",
            "rad",
            start=math.pi / 3,
            min=1e-3,
            max=3.1,
        ),
        Var(
            "maps_path",
            "String",
            "parameter",
            "fixed",
            "learned maps to load (.npz written by Brain.save_maps); "
            "empty: the maps shipped in the FMU's resources if it was built with some, else naive gains",
            start="",
        ),
        Var(
            "maps_save_path",
            "String",
            "parameter",
            "fixed",
            "if not empty, the learned maps are written to this file at terminate (atomically)",
            start="",
        ),
        Var(
            "learn_grid",
            "Real",
            "parameter",
            "fixed",
            "spacing of the learning goals (mode learn): a grid over the workspace, visited in serpentine order",
            "m",
            start=cfg.learn_grid,
            min=GRID_SPACING_RANGE[0],
            max=GRID_SPACING_RANGE[1],
        ),
        Var(
            "use_cue",
            "Boolean",
            "parameter",
            "tunable",
            "bias looking towards objects of hue cue_hue (false: every colour is salient)",
            start=False,
        ),
        Var(
            "cue_hue",
            "Real",
            "parameter",
            "tunable",
            "hue of the colour cue (OpenCV/HSV hue in degrees, 0..360)",
            "deg",
            start=0.0,
            min=HUE_RANGE[0],
            max=HUE_RANGE[1],
        ),
    ]
    for name, (unit, text) in LOOKING_PARAMETERS.items():
        v.append(
            Var(
                f"looking.{name}",
                "Real",
                "parameter",
                "fixed",
                text,
                unit,
                start=float(getattr(looking, name)),
                # A time constant must be larger than dt (Euler stability; checked at initialisation). FMI's bounds
                # are constants and inclusive, so the declared one is the smallest dt.
                min=MIN_DT if name.startswith("tau_") else 0.0,
            )
        )
    v += [
        # -- inputs ----------------------------------------------------------------------------------------------
        Var("mode", "Integer", "input", "discrete", f"task of the brain: {modes}", start=0, min=0, max=len(MODES) - 1),
        Var(
            "head_q",
            "Real",
            "input",
            "continuous",
            "head joint positions (pan, tilt)",
            "rad",
            shape=(2,),
            start=0.0,
            min=-MAX_JOINT_ABS,
            max=MAX_JOINT_ABS,
        ),
        Var(
            "arm_q",
            "Real",
            "input",
            "continuous",
            "arm joint positions lwr_joint_1..7 (proprioception)",
            "rad",
            shape=(7,),
            start=0.0,
            min=-MAX_JOINT_ABS,
            max=MAX_JOINT_ABS,
        ),
        Var(
            "hand_pos",
            "Real",
            "input",
            "continuous",
            "hand position (x, y, z) in base_link from forward kinematics",
            "m",
            shape=(3,),
            start=0.0,
            min=-MAX_POSITION_ABS,
            max=MAX_POSITION_ABS,
        ),
        Var(
            "retina",
            "Real",
            "input",
            "continuous",
            f"camera image shrunk to {retina.width}x{retina.height} "
            "(area averaging), RGB, row-major (row, column, channel), 8-bit value / 255 (0..1; values outside are "
            "clipped)",
            shape=retina.shape,
            start=0.0,
            min=0.0,
            max=1.0,
            clipped=True,
        ),
        # -- outputs ---------------------------------------------------------------------------------------------
        Var(
            "head_velocity",
            "Real",
            "output",
            "discrete",
            "commanded head joint velocities (pan, tilt)",
            "rad/s",
            shape=(2,),
        ),
        Var(
            "hand_velocity",
            "Real",
            "output",
            "discrete",
            "commanded hand linear velocity (vx, vy, vz) in base_link",
            "m/s",
            shape=(3,),
        ),
        Var("steps", "Integer", "output", "discrete", "internal Euler steps done since the start"),
    ]
    nodes, gates, peaks, counters = telemetry_keys(brain)
    v += [Var(f"nodes.{n}", "Real", "output", "discrete", f"output of node {n} (sigmoid, 0..1)") for n in nodes]
    v += [Var(f"gates.{g}", "Real", "output", "discrete", f"learning gate {g} (0..1)") for g in gates]
    for p, n in peaks.items():
        v.append(
            Var(
                f"peaks.{p}",
                "Real",
                "output",
                "discrete",
                f"peak position {p} (0 while there is no peak)",
                peak_unit(p),
                shape=(n,),
            )
        )
        v.append(Var(f"peak_valid.{p}", "Boolean", "output", "discrete", f"true while peak {p} exists"))
    v += [Var(f"counters.{c}", "Integer", "output", "discrete", counter_description(c)) for c in counters]
    return tuple(v)
