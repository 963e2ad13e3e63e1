"""The fields and nodes of the looking system, added to an :class:`~brain.dnf.Architecture` (paper Fig. 2).

Fields (x, y: image cells; pan, tilt: gaze cells):

- ``perceptual`` (x, y, hue): camera input (colour strength) + colour cue along hue; detection regime.
- ``target`` (x, y): the perceptual output's maximum over hue while ``select`` is on; selects one object (global
  inhibition, and an inhibitory surround for close neighbours), with foveal inhibition (gated by ``fovea_on``) so
  that in free looking the object already looked at is not chosen again;
- ``target_memory`` (x, y): holds the selected target's retinal position (self-sustained) through the saccade and
  the adaptation window, also when the object is gone (memory saccades).
- ``error`` (x, y): perceptual output after the saccade (gated by ``sbg_done``) with a broad foveal bias: the
  post-saccadic position of the target, read out as the retinal error.
- ``motor_memory`` (pan, tilt): the head position, tracked while ``select`` is on and held during the saccade.
- ``gaze_prediction`` (pan, tilt): motor memory + the integrated motor signal: where the gaze will be.
- ``foveal_hue`` (hue) and its memory trace ``visited_hue``: the colour fixated last, inhibited for a few seconds
  (inhibition of return, on in free looking).

Nodes, the saccadic burst generator after the brainstem model the paper's refs build on (long-lead burst ``trigger``,
omnipause ``opn``, excitatory burst ``ebn`` whose output is the velocity profile, inhibitory burst ``ibn`` that ends the
burst, ``sbg_done`` that holds "saccade finished"), and the organisation of a fixation (``select``, ``err_peak``,
``adapt`` the adaptation window, ``eof`` end of fixation, which resets target, error and motor memory, and
``centre``, the fixation correction that pulls the gaze onto the target in the adaptation window when a task needs
a precise fixation: input ``centre_on``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from brain.dnf import (
    Architecture,
    ExternalInput,
    Field,
    GaussInput,
    Kernel,
    Logistic,
    MemoryTrace,
    Node,
    Projection,
)
from brain.perception import RetinaParams
from brain.rate_code import Axis


@dataclass(frozen=True)
class LookingParams:
    """Sizes, couplings and time constants of the looking system (defaults tuned on CAREN; see docs/history.md)."""

    retina: RetinaParams = field(default_factory=RetinaParams)
    pan: Axis = Axis(-1.0, 1.0, 48)  # gaze space [rad], 48 x 30 cells: the table and the hand with margin
    tilt: Axis = Axis(0.3, 1.4, 30)
    gain_blocks_retina: tuple[int, int] = (8, 8)  # pooling of the target field onto the gain map
    gain_blocks_gaze: tuple[int, int] = (8, 5)  # pooling of the motor memory onto the gain map
    motor_sign: tuple[float, float] = (-1.0, 1.0)  # sign of the naive pan/tilt gains (turn towards +x / +y)
    naive_gain_factor: float = 0.5  # naive gains: this fraction of one image cell's angle per cell
    burst_integral: float = 0.24  # integral of f(ebn) over one burst of these nodes [s]
    tau_adapt: float = 0.15  # gain adaptation time constant [s]
    gain_spread: tuple[float, float] = (2.0, 1.0)  # smoothing of an adaptation along retina / gaze [map cells]
    # The gain map's quadratic terms x^2/s, xy/s, y^2/s of the retinal offset (brain.gain_map), s in cells; None: a
    # linear map. With them a wider smoothing helps (the terms vary slowly over the map); without, it hurt.
    gain_quadratic_scale: float | None = 16.0
    error_offset: float = 2.0  # r0: offsets below it say little about the gain [cells]
    camera_weight: float = 5.0
    cue_weight: float = 3.0
    fovea_inhibition: float = -8.0
    fovea_sigma: float = 1.5  # [cells]
    ior_weight: float = -8.0  # inhibition of a just-fixated colour (free looking)
    ior_decay: float = 4.0  # [s] how long a fixated colour stays inhibited
    # Fixation correction: after a saccade, while the error field holds the target, the gaze is pulled towards it,
    # dq/dt = centring_rate * M e exp(-|e|^2 / (2 centring_range^2)) f(centre) (M the gain map, e the retinal error):
    # e relaxes to zero at this rate. Slow against the perceptual field's time constant, so that the lagging percept
    # of the landing hardly counts; a small basin (a 5 cm ball is ~4 cells wide), so that a landing on another object
    # (neighbours ~6 cells apart) is not pulled away from.
    centring_rate: float = 8.0  # [1/s]
    centring_range: float = 2.0  # [cells]
    error_inhibition: float = -0.5  # global inhibition of the error field: it selects one percept
    # The target field's inhibitory surround (integral, sigma [cells]): neighbouring percepts compete. With a global
    # inhibition alone two equal objects 4-5 cells apart kept a peak each (two balls 10-13 cm apart far out on the
    # table, seen from the survey gaze): the target memory merged them and the saccade went between.
    target_surround: tuple[float, float] = (40.0, 4.0)
    # The target field selects among objects seen at once, in cue-less sequences several equally salient ones. Its
    # input is the perceptual output's maximum over hue, the same for every object: an object whose hue falls between
    # two bins is detected in both, and through the sum over hue it counted twice (two such balls of four kept a peak
    # each, and every saccade went between them). Its output is a logistic, whose resting output is ~1e-9 (the
    # default sigmoid's is ~0.001 a cell, ~3 over the field, which weighed in the global inhibition as much as a
    # peak): so the global inhibition acts through the peaks only and can be strong enough that one peak stands.
    # At -2.0 a lone ball's peak no longer formed.
    target_beta: float = 4.0
    target_inhibition: float = -1.0
    # With centre_on the error field prefers the percept nearest the fovea among neighbours (objects a few cells
    # apart): a Gaussian bias this wide [cells] and this strong, beside the broad one every saccade has.
    fixation_bias_sigma: float = 4.0
    fixation_bias: float = 2.0
    tau_field: float = 0.05
    tau_burst: float = 0.02
    perceptual_precision: str = "single"  # the perceptual field and its camera input: "single" (float32) or "double"
    # After a saccade the error field looks for the saccade's target colour: hue bins holding at least this fraction
    # of the target's strongest bin count fully, the others not at all (None: every hue counts).
    error_hue_floor: float | None = 0.5
    # A gate node at rest still outputs its sigmoid's tail (~0.001); the couplings it gates are skipped while its
    # output is below this (for the perceptual field's read-outs a full 49k-cell pass every step for next to no input).
    gate_floor: float = 0.01
    eof_hold: float = 4.0  # the end of fixation's input from the target memory's peak while it is on


def add_looking(arch: Architecture, p: LookingParams = LookingParams()) -> None:
    """Add the looking system's elements and couplings to ``arch``."""
    X, Y, H = p.retina.shape
    P, T = p.pan.cells, p.tilt.cells
    centre = ((X - 1) / 2, (Y - 1) / 2)

    # -- inputs -----------------------------------------------------------------------------------------------------
    arch.add(ExternalInput("camera", (X, Y, H), precision=p.perceptual_precision))
    arch.add(ExternalInput("colour_cue", (H,)))
    arch.add(ExternalInput("hue_share", (X, Y, H), precision=p.perceptual_precision))
    arch.add(ExternalInput("look_task", ()))  # the intention "move head" / "look" from behavioural organisation
    arch.add(GaussInput("head_position", (P, T), amplitude=6.0, center=(P / 2, T / 2), sigma=1.5))
    arch.add(GaussInput("prediction_input", (P, T), amplitude=0.0, center=(P / 2, T / 2), sigma=1.5))
    arch.add(GaussInput("fovea", (X, Y), amplitude=1.0, center=centre, sigma=p.fovea_sigma))
    arch.add(GaussInput("fovea_bias", (X, Y), amplitude=1.0, center=centre, sigma=12.0))
    arch.add(GaussInput("fixation_bias", (X, Y), amplitude=1.0, center=centre, sigma=p.fixation_bias_sigma))
    arch.add(
        GaussInput("fovea_weights", (X, Y, H), amplitude=1.0, center=(*centre, 0.0), sigma=(5.0, 5.0, 1e3))
    )  # flat along hue
    arch.add(ExternalInput("ior_on", ()))  # inhibition of return (free looking); off while a colour is cued
    # Foveal inhibition of the target field: on while looking (the next saccade goes elsewhere); off while a task of
    # the behavioural organisation cues one thing (the hand, an object), so that a cued object the gaze is already on
    # is still selected (a small corrective saccade) and "move head" is satisfied.
    arch.add(ExternalInput("fovea_on", ()))
    # Fixation correction (``centre``): on in the tasks that use where the gaze rests (reaching, learning).
    arch.add(ExternalInput("centre_on", ()))

    # -- fields -----------------------------------------------------------------------------------------------------
    # Detection regime: local excitation only (one separable component keeps this 49k-cell field cheap), in single
    # precision (the brain's largest field by far: its step takes about half the time of double precision).
    arch.add(
        Field(
            "perceptual",
            (X, Y, H),
            tau=p.tau_field,
            h=-5.0,
            borders=("zero", "zero", "cyclic"),
            kernel=Kernel.gauss(3.0, (1.5, 1.5, 1.0)),
            global_inhibition=-0.002,
            precision=p.perceptual_precision,
        )
    )
    arch.connect("camera", "perceptual", p.camera_weight)
    arch.connect("colour_cue", "perceptual", p.cue_weight, projection=Projection((2,)))

    # Target selection (selective: an inhibitory surround and global inhibition, no memory) feeds the target memory
    # (self-sustained).
    arch.add(
        Field(
            "target",
            (X, Y),
            tau=p.tau_field,
            h=-5.0,
            kernel=Kernel.mexican_hat(30.0, 1.5, *p.target_surround),
            global_inhibition=p.target_inhibition,
            sigmoid=Logistic(p.target_beta),
        )
    )
    arch.connect(
        "perceptual",
        "target",
        6.0,
        projection=Projection((0, 1, None), "max"),
        gate="select",
        gate_floor=p.gate_floor,
    )
    arch.connect("fovea", "target", p.fovea_inhibition, gate="fovea_on")
    arch.connect("eof", "target", -15.0)

    memory = dict(h=-5.0, kernel=Kernel.mexican_hat(40.0, 2.0, 20.0, 4.0), global_inhibition=-0.05)
    arch.add(Field("target_memory", (X, Y), tau=p.tau_field, **memory))
    arch.connect("target", "target_memory", 9.0)
    arch.connect("eof", "target_memory", -60.0)

    arch.add(
        Field(
            "error",
            (X, Y),
            tau=p.tau_field,
            h=-5.0,
            kernel=Kernel.gauss(12.0, 2.0),
            global_inhibition=p.error_inhibition,
        )
    )
    arch.add(ExternalInput("error_hues", (X, Y, H), initial=1.0, precision=p.perceptual_precision))
    arch.connect(
        "perceptual",
        "error",
        6.0,
        projection=Projection((0, 1, None)),
        gate="sbg_done",
        pattern="error_hues" if p.error_hue_floor is not None else None,
        gate_floor=p.gate_floor,
    )
    arch.connect("fovea_bias", "error", 2.0, gate="sbg_done", gate_floor=p.gate_floor)
    arch.connect("fixation_bias", "error", p.fixation_bias, gate="centre_on", gate_floor=0.5)
    arch.connect("eof", "error", -15.0)

    arch.add(Field("motor_memory", (P, T), tau=p.tau_field, **memory))
    arch.connect("head_position", "motor_memory", 1.0, gate="select", gate_floor=p.gate_floor)
    arch.connect("eof", "motor_memory", -60.0)

    arch.add(Field("gaze_prediction", (P, T), tau=p.tau_field, **memory))
    arch.connect("prediction_input", "gaze_prediction", 1.0)
    arch.connect("trigger", "gaze_prediction", -25.0)  # a new saccade replaces the old prediction

    # Inhibition of return: the colour found at the fovea at the end of a saccade is remembered for a few seconds
    # (a memory trace over hue) and lowers the perceptual field for that colour, so that in free looking the next
    # saccade goes to another object instead of back to the most salient one.
    arch.add(Field("foveal_hue", (H,), tau=p.tau_field, h=-5.0, kernel=Kernel.gauss(2.0, 1.0), borders="cyclic"))
    arch.connect(
        "perceptual",
        "foveal_hue",
        4.0,
        projection=Projection((None, None, 0)),
        pattern="fovea_weights",
        gate="adapt",
        gate_floor=p.gate_floor,
    )
    arch.add(MemoryTrace("visited_hue", "foveal_hue", tau_build=0.2, tau_decay=p.ior_decay))
    arch.connect("visited_hue", "perceptual", p.ior_weight, projection=Projection((2,)), gate="ior_on")

    # -- saccadic burst generator and fixation organisation --------------------------------------------------------
    node = dict(h=-5.0, tau=p.tau_field)
    arch.add(Node("select", self_excitation=0.0, **node))  # fixating, ready to pick a target
    arch.connect("look_task", "select", 3.0)
    arch.connect("opn", "select", 3.0)
    arch.connect("sbg_done", "select", -10.0)
    arch.connect("eof", "select", -10.0)

    arch.add(Node("trigger", self_excitation=2.0, **node))
    arch.connect("target_memory", "trigger", 3.5, projection=Projection((None, None), "max"))
    arch.connect("look_task", "trigger", 3.5)
    arch.connect("sbg_done", "trigger", -10.0)

    arch.add(Node("opn", h=2.0, tau=p.tau_burst))
    arch.connect("trigger", "opn", -6.0)

    arch.add(Node("ebn", h=-5.0, tau=p.tau_burst, self_excitation=2.0))
    arch.connect("trigger", "ebn", 7.0)
    arch.connect("opn", "ebn", -8.0)
    arch.connect("ibn", "ebn", -12.0)

    arch.add(Node("ibn", h=-5.0, tau=0.1, self_excitation=6.0))  # bistable: once on, it holds the burst off
    arch.connect("ebn", "ibn", 6.0)
    arch.connect("opn", "ibn", -8.0)  # ... until the omnipause neurons resume

    arch.add(Node("sbg_done", self_excitation=6.0, **node))
    arch.connect("ibn", "sbg_done", 7.0)
    arch.connect("eof", "sbg_done", -12.0)

    arch.add(Node("err_peak", **node))
    arch.connect("error", "err_peak", 6.0, projection=Projection((None, None), "max"))

    arch.add(Node("adapt", **node))
    arch.connect("sbg_done", "adapt", 3.5)
    arch.connect("err_peak", "adapt", 3.5)

    # Fixation correction: the adaptation window (a saccade has ended and the error field holds its target) in a
    # task that asks for it. Its output scales the corrective gaze velocity (LookingSystem.after_step).
    arch.add(Node("centre", **node))
    arch.connect("adapt", "centre", 3.5)
    arch.connect("centre_on", "centre", 3.5)

    arch.add(Node("eof", h=-5.0, tau=0.3, self_excitation=2.0))
    arch.connect("sbg_done", "eof", 6.0)
    # Once on, the end of fixation holds itself while the target memory it resets still has a peak: its pulse is
    # short (it switches off its own input, sbg_done), and a memory driven harder than usual (a target field that
    # stayed on through the fixation) outlived it, re-triggered a saccade to the stale offset and taught the gain
    # map that saccade's error (measured: the tilt gain halved in one such cycle).
    arch.connect(
        "target_memory",
        "eof",
        p.eof_hold,
        projection=Projection((None, None), "max"),
        gate="eof",
        gate_floor=p.gate_floor,
    )
