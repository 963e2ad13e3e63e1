"""Choosing the next object in an autonomous sequence (the paper's Fig. 9): a memory of the objects already reached,
a survey gaze before each choice, and a search that clears the memory when nothing is left to choose.

The paper leaves open how its system picks one object after the other; here it is a few more dynamical elements,
active in cue-less reaching only (input ``seq_on``; every coupling from them into the rest is gated by it):

- ``seq.store`` (node): on while ``org.cos_move_head`` (the gaze has landed on the object chosen for this reach)
  AND ``seq_on`` AND NOT ``org.move_hand`` / ``org.cos_move_hand`` (the arm has not started): the moment to
  remember what the gaze rests on. Later the hand covers the object (at the end of a reach the fovea sees mostly
  the hand), so it is read early.
- ``seq.reached`` (hue): a self-sustained working-memory field of the colours of reached objects. While ``seq.store``
  is on it receives the perceptual field's output at the fovea (projected onto hue, weighted by a narrow Gaussian
  ``seq.fovea`` so that a neighbouring object does not count): the hue bins in which the fixated object is
  detected. The Gaussian sits where the error field selected the target after the saccade (:func:`store_centre`),
  not at the image centre: the store begins as soon as the gaze has landed, and a saccade to one of two objects
  ~5 retina cells apart (the arc's ends) can land between them, ~2.5 cells from each, where a centred Gaussian
  stored both hues and the neighbour was never chosen (with the hand target's activation read-out, each of three
  learned maps); the fixation correction then moves the gaze onto the selected one. A selection farther from the
  centre than ``selection_radius`` is beyond the correction's reach: the saccade landed on another object, which
  the correction then centres and the hand will reach, so the Gaussian sits at the image centre (before, with the
  Gaussian always on the selection, a saccade to arc_3 that landed on arc_2, 7 cells from its target, stored
  arc_3's colour: arc_2 was reached, 4.5 cm off with the gaze left 2 cm beside it, then again later, and arc_3
  never; seed 3's maps with the even gaze code). The memory keeps the hues as peaks (self-excitation within a bin
  only, no global inhibition: several at once, and a peak does not spread to the neighbouring bin, which may hold a
  neighbouring object's colour; an object's hue falls between two bins and is detected in one or both). Its output
  inhibits the perceptual field at those hues, so those objects are no longer candidates for the target field.
  Unlike the looking system's inhibition of return (``visited_hue``, a trace that fades in seconds), it does not
  fade: every object in the scene is reached once before any is reached again. It takes the place of that
  inhibition of return in a sequence (``ior_on`` is off there), which would also take the object out of the
  perceptual field before it is stored.
- ``seq.colour`` (hue): the colour choice, a selective field over hue. The objects of a sequence are all equally
  salient, and two close together (5 cm balls 7-8 cm apart, touching in the image) made one blob in the target field,
  whose peak formed between them: the saccade landed between, the store read both colours, and one ball was chosen again
  and again, another never. The perceptual field keeps their colours apart where their places touch, so choosing a
  colour first leaves one object to choose a place for. The choice's peak raises that colour in the perceptual field and
  lowers every colour as much, so that the other objects fall below threshold there; the target field is held below
  threshold until a colour is chosen. Its input per hue bin is the strongest perceptual output there weighted by the
  cell's share of that bin (the retina's split of a hue between its two nearest bins, input ``hue_share``): the bin that
  holds most of an object's hue is chosen, not the other one, which the perceptual field may detect too. Unweighted,
  after orange (between bins 1 and 2) was reached, its detection in bin 2 was chosen, bin 2 is also yellow's, and orange
  was reached nine times in ten while yellow, green and cyan were not (five balls of warm hues, 24 deg apart). The
  choice holds itself through what it boosts while the gaze rests on its object and the hand reaches, and lets go after
  the reach, when the reached memory takes that colour out of the percept and out of the choice (both gated by
  ``seq.avoid``).
- ``seq.survey`` (node): switched on by ``org.cos_reach`` (a reach is done) and self-sustained until the sensor
  input ``seq.at_home`` (:func:`at_home`) says the head is back at the survey gaze (``home_gaze``, from where the
  whole workspace is in view), driven there by :func:`homing_velocity`, and the hand back at its home
  (``home_hand``), driven there by the arm's heading dynamics with the home as target (Eq. (3), declared obstacles
  included; ``brain.controller``); meanwhile it inhibits "move head", so the next object is chosen from the survey
  gaze, where every saccade starts in the well-learned middle of the gain map, and with the arm out of the view: a
  hand left on the object just reached hid an object behind it from the camera (yellow at (0.45, -0.10) and orange
  at (0.75, -0.20)), the search found nothing, cleared the memory, and orange was reached once in nine.
- ``seq.search`` (node): the "move head" intention is on but no target is being looked at (no peak in the target
  memory, no saccade): it integrates slowly (``search_tau``). When it is on, the head turns back to the survey gaze
  (an object not yet reached may only have been out of view) and the target field is lifted (with many equally
  salient objects its competition can settle just below threshold); the lift is less than the colour choice's wait
  (``colour_wait``), so it helps only once a colour is chosen. If an object is there, the target field selects it
  and the target memory's peak switches the search off.
- ``seq.clear`` (node): the search has lasted (``clear_tau``) with the head back at the survey gaze, so every
  object in view has been reached: it clears ``seq.reached`` and the round begins again. With the colours free the
  target field selects, the search node is switched off, and ``seq.clear`` relaxes.

The memory is over colour, so objects of one colour count as one; scenes for sequences give each object its hue.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brain.dnf import Architecture, ExternalInput, Field, GaussInput, Kernel, Node, Projection


@dataclass(frozen=True)
class SequencingParams:
    store_input: float = 5.0  # perceptual output at the fovea -> reached memory, while seq.store is on
    fovea_sigma: float = 1.5  # [retina cells] a 5 cm ball is ~4 cells wide; neighbours on the arc ~6 cells
    # [retina cells] seq.fovea sits on the error field's selection only this close to the image centre: twice the
    # fixation correction's basin (LookingParams.centring_range), from where it pulls the gaze onto the selection.
    # Farther, the saccade landed on another object: the store reads at the image centre, and the correction centres
    # that object (LookingSystem.fovea_fallback), where the hand will go.
    selection_radius: float = 4.0
    memory_excitation: float = 8.0  # integral of the self-excitation kernel (centre weight ~7): sustains a peak alone
    memory_sigma: float = 0.35  # [hue bins] within one bin: the arc's nine hues are ~1.5 bins apart
    inhibition: float = -8.0  # reached memory -> perceptual field, along hue
    search_tau: float = 1.0  # [s] the search node crosses threshold ~1.8 s after "move head" found nothing
    search_boost: float = 2.0  # seq.search -> target field (homogeneous)
    clear_tau: float = 1.0  # [s] seq.clear crosses threshold ~1.8 s after the search began
    clear: float = -30.0  # seq.clear -> reached memory
    home_gaze: tuple[float, float] = (0.0, 0.9)  # [rad] pan, tilt overlooking CAREN's workspace (its reset gaze)
    home_rate: float = 3.0  # [1/s] lambda of the homing dynamics (0.5 rad closes to 0.03 rad in 0.9 s)
    home_tolerance: float = 0.03  # [rad] "at the survey gaze" (seq.at_home)
    # Where the hand returns to after each reach [m] (base_link, table plane); None: where it was when the sequence
    # began (CAREN: its reset posture beside the workspace, out of the camera's way).
    home_hand: tuple[float, float] | None = None
    hand_tolerance: float = 0.02  # [m] "the hand is back" (part of seq.at_home)
    # The colour choice (seq.colour; see the module docstring). Its input is, per hue bin, the strongest perceptual
    # output weighted by the cell's share of that bin (the retina's split of its hue between two bins): a bin that
    # holds at least ~42 % of an object's hue (5 / colour_input) can be chosen, its other bin not. One winner: a
    # peak of one or two bins sustains itself against the global inhibition while it has input, two separate ones
    # do not; local excitation stronger than the global inhibition, or its steep sigmoid makes the winner oscillate
    # about threshold from step to step (seen with 4 / -4).
    colour_input: float = 12.0
    colour_excitation: float = 14.0  # integral of the local excitation (centre weight ~7, one bin off ~3)
    colour_sigma: float = 0.8  # [hue bins]: a peak takes in the neighbouring bin when the object is detected there
    colour_inhibition: float = -5.0
    colour_boost: float = 3.0  # the chosen colour -> perceptual field (+), every colour (-)
    # seq_on lowers the target field by this, the choice's peak lifts it back: the target field waits for a colour.
    # More than the search's lift (search_boost) and the percept's input above threshold, so that neither selects
    # a place of no chosen colour (with 3 the search selected a reached ball's weak second bin, again and again).
    colour_wait: float = 6.0
    # Reached colours -> colour choice, bin by bin: a reached colour is not chosen again until the memory is cleared
    # (the arc's neighbouring hues are ~1.5 bins apart: smoothed over +-1 bin it blocked every other arc ball).
    colour_reached: float = -50.0
    colour_release: float = -50.0  # seq.missed -> colour choice: a saccade landed on another object, let go


def homing_velocity(p: SequencingParams, head_q: np.ndarray, drive: float) -> np.ndarray:
    """Head velocity back to the survey gaze: dq/dt = lambda (q_home - q) d, with d = min(1, f(u_survey) +
    f(u_search)) [rad/s]."""
    return p.home_rate * (np.asarray(p.home_gaze, float) - np.asarray(head_q, float)[:2]) * min(1.0, float(drive))


def at_home(p: SequencingParams, head_q: np.ndarray, hand_xy=None, hand_home=None) -> bool:
    """The sensor signal of ``seq.at_home``: the head is within ``home_tolerance`` of the survey gaze and, when a
    ``hand_home`` is given, the hand (x, y) within ``hand_tolerance`` of it."""
    head_ok = np.max(np.abs(np.asarray(p.home_gaze, float) - np.asarray(head_q, float)[:2])) < p.home_tolerance
    if hand_home is None:
        return bool(head_ok)
    d = np.asarray(hand_home, float) - np.asarray(hand_xy, float)[:2]
    return bool(head_ok and math.hypot(d[0], d[1]) < p.hand_tolerance)


def landed_elsewhere(error: np.ndarray, radius: float) -> bool:
    """The sensor signal of ``seq.missed``: the error field's selection after the saccade lies farther than
    ``radius`` cells from the image centre, beyond the fixation correction's reach: the saccade landed on another
    object (False while no selection is known)."""
    return bool(np.isfinite(error).all() and math.hypot(float(error[0]), float(error[1])) > radius)


def store_centre(error: np.ndarray, centre: np.ndarray, radius: float = math.inf) -> tuple[float, float, float]:
    """Where ``seq.fovea`` is centred [retina cells, hue]: on the object the error field selected after the saccade
    (``centre + error``) when it lies within ``radius`` cells of the image centre, the one the gaze is settling on;
    otherwise on the image centre, where the gaze rests (no selection yet, or a saccade that landed on another
    object, too far from its target for the fixation correction to pull the gaze over)."""
    if np.isfinite(error).all() and not landed_elsewhere(error, radius):
        return float(centre[0] + error[0]), float(centre[1] + error[1]), 0.0
    return float(centre[0]), float(centre[1]), 0.0


def add_sequencing(arch: Architecture, p: SequencingParams | None = None) -> None:
    """Add the reached-colour memory, the survey, search and clear nodes (needs the looking system and the
    organisation)."""
    p = p or SequencingParams()
    X, Y, H = arch.shape_of("camera")
    arch.add(ExternalInput("seq_on", ()))  # cue-less reaching (a sequence among the objects on the table)
    arch.add(
        GaussInput(
            "seq.fovea",
            (X, Y, H),
            amplitude=1.0,
            center=((X - 1) / 2, (Y - 1) / 2, 0.0),
            sigma=(p.fovea_sigma, p.fovea_sigma, 1e3),
        )
    )  # flat along hue

    arch.add(Node("seq.store", tau=0.03, h=-5.0))
    arch.connect("org.cos_move_head", "seq.store", 3.0)
    arch.connect("seq_on", "seq.store", 3.0)
    arch.connect("org.move_hand", "seq.store", -6.0)
    arch.connect("org.cos_move_hand", "seq.store", -6.0)  # the hand has arrived and covers the object

    arch.add(
        Field(
            "seq.reached",
            (H,),
            tau=0.05,
            h=-5.0,
            kernel=Kernel.gauss(p.memory_excitation, p.memory_sigma),
            borders="cyclic",
        )
    )
    arch.connect(
        "perceptual",
        "seq.reached",
        p.store_input,
        projection=Projection((None, None, 0)),
        pattern="seq.fovea",
        gate="seq.store",
        gate_floor=0.01,
    )  # skipped while seq.store is off
    # The memory keeps reached colours out of the choice of the next target (seq.avoid), not out of sight: while
    # the gaze rests on the chosen object and the arm reaches for it, that object stays perceived.
    arch.add(Node("seq.avoid", tau=0.05, h=-5.0))
    arch.connect("seq_on", "seq.avoid", 6.0)
    arch.connect("org.cos_move_head", "seq.avoid", -6.0)
    arch.connect(
        "seq.reached", "perceptual", p.inhibition, projection=Projection((2,)), gate="seq.avoid", gate_floor=0.01
    )

    # Survey: after each reach the head turns back to the survey gaze before the next object is chosen.
    arch.add(ExternalInput("seq.at_home", ()))
    arch.add(Node("seq.survey", tau=0.05, h=-5.0, self_excitation=5.0))
    arch.connect("org.cos_reach", "seq.survey", 4.0)
    arch.connect("seq_on", "seq.survey", 2.0)
    arch.connect("seq.at_home", "seq.survey", -10.0)
    # Gated by seq_on, like every coupling from these elements into the rest: other tasks run exactly as without them.
    arch.connect("seq.survey", "org.move_head", -8.0, gate="seq_on")

    arch.add(Node("seq.search", tau=p.search_tau, h=-5.0))
    arch.connect("org.move_head", "seq.search", 6.0)
    arch.connect("target_memory", "seq.search", -10.0, projection=Projection((None, None), "max"))
    arch.connect("sbg_done", "seq.search", -10.0)
    # While searching, the target field is lifted: with many equally salient objects in view its competition can
    # settle just below threshold (no selection at all); the lift makes it select one. Without a chosen colour (all
    # reached) the lift stays below the colour choice's wait, and below threshold.
    arch.connect("seq.search", "target", p.search_boost, gate="seq_on")

    # The colour choice (module docstring): one hue, chosen from what is perceived and not yet reached; only in a
    # sequence (every coupling gated by seq_on).
    arch.add(
        Field(
            "seq.colour",
            (H,),
            tau=0.05,
            h=-5.0,
            kernel=Kernel.gauss(p.colour_excitation, p.colour_sigma),
            global_inhibition=p.colour_inhibition,
            borders="cyclic",
        )
    )
    arch.connect(
        "perceptual",
        "seq.colour",
        p.colour_input,
        projection=Projection((None, None, 0), "max"),
        pattern="hue_share",
        gate="seq_on",
        gate_floor=0.01,
    )
    # Gated like the memory's inhibition of the percept (seq.avoid): the choice is held while the gaze rests on the
    # object and the hand reaches, and lets go once the reach is done.
    arch.connect("seq.reached", "seq.colour", p.colour_reached, gate="seq.avoid", gate_floor=0.01)
    # A saccade that landed on another object (seq.missed, :func:`landed_elsewhere`) lets go of the choice: the
    # object the gaze rests on comes back into the percept, so that the fixation correction centres it and the store
    # reads its colour, as without a choice (the hand reaches where the gaze rests).
    arch.add(ExternalInput("seq.missed", ()))
    arch.connect("seq.missed", "seq.colour", p.colour_release, gate="seq_on")
    arch.connect("seq.colour", "perceptual", p.colour_boost, projection=Projection((2,)), gate="seq_on")
    chosen = Projection((None,), "max")  # 1 while a colour is chosen, ~0 before
    arch.connect("seq.colour", "perceptual", -p.colour_boost, projection=chosen, gate="seq_on")
    arch.connect("seq_on", "target", -p.colour_wait)
    arch.connect("seq.colour", "target", p.colour_wait, projection=chosen, gate="seq_on")

    arch.add(Node("seq.clear", tau=p.clear_tau, h=-5.0))
    arch.connect("seq.search", "seq.clear", 6.0)
    arch.connect("seq.clear", "seq.reached", p.clear)
