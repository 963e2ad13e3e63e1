"""The fields of reaching, added to the same :class:`~brain.dnf.Architecture` as looking (paper Fig. 1, Sec. III-C).

- ``reach.gaze`` (pan, tilt): the gaze direction, fed by the head's proprioception (a Gaussian at head_q, on the
  looking system's gaze axes); input-driven, so it always follows the head.
- ``reach.hand`` (x_hand, y_hand): the proprioceptive hand position in the table plane, fed by obs.hand_pos[:2].
- ``reach.map``: the 4-D coupling W(pan, tilt, x_hand, y_hand) between them, learned by Eq. (2) with
  c_learn = output of ``org.learn_window`` (the robot looks at its hand during a learning act); read out from the gaze
  field into hand space, I(x, y) = sum_(pan, tilt) W f(u_gaze).
- ``reach.hand_target`` (x, y): the hand target. It is boosted by the "move hand" intention (no peak without it) and
  receives the map's read-out while reaching (gated by ``org.reach``) or the internally generated proprioceptive goal
  while learning (gated by ``org.learn``). Its centroid is the arm's target.

Both gaze and hand fields use a logistic sigmoid of moderate slope: graded outputs make Eq. (2)'s learning regions
finite Gaussian-like blobs, so the read-out between two learned grid nodes is a weighted mixture of both, and the hand
target's centroid interpolates (the "local generalisation" of the paper's Sec. IV).
"""

from __future__ import annotations

from dataclasses import dataclass, field

from brain.dnf import Architecture, Field, GaussInput, HebbianCoupling, Kernel, Logistic
from brain.rate_code import Axis
from brain.reaching.arm import ArmParams


@dataclass(frozen=True)
class ReachingParams:
    """Hand space: the workspace x in [0.40, 0.80] m, y in [-0.30, 0.30] m of base_link with 10 cm margin, 2 cm cells:
    the proprioceptive blob of a node at the workspace's edge (hand_sigma, 5 cm) fits inside the field. With 4 cm
    margin it was cut at the border, and the hand target's centroid moved inwards there (96 targets between the
    nodes, one gain map, maps of the 10 cm grid: mean / max error 1.92 / 4.52 cm with 4 cm margin, 1.65 / 3.69 cm
    with 10 cm; 2.5 cm cells with 10 cm margin, a smaller field than before, 1.81 / 3.86 cm).
    Gaze space: the head directions that look at the workspace (CAREN: pan +-0.56 rad, tilt 0.58-0.93 rad) with
    margin, pan in 0.033 rad cells, tilt on a log-scaled axis (``gaze_tilt``, below): finer than the looking
    system's gaze space, which must cover the whole table."""

    hand_x: Axis = Axis(0.30, 0.90, 30)
    hand_y: Axis = Axis(-0.40, 0.40, 40)
    gaze_pan: Axis = Axis(-0.8, 0.8, 48)
    # The tilt axis is log-scaled (brain.rate_code.Axis): seen from the head, the learning nodes' tilts lie closer
    # together the further out they are (neighbours along x 4.7 linear tilt cells apart at x = 0.7-0.8 m, 7.8 at
    # 0.4-0.5 m); cells a fixed fraction of the tilt wide make those spacings nearly even (ratio 1.66 -> ~1.1).
    gaze_tilt: Axis = Axis(0.45, 1.05, 48, "log")
    # Widths of the proprioceptive Gaussian gaze input [cells] (pan, tilt). The read-out between two nodes mixes both
    # by the overlap of their gaze blobs: too little overlap snaps to the nearest node, too much pulls the read-out
    # towards the neighbours (at an edge, where they lie on one side only, inwards). The pan width grows with the
    # tilt, gaze_sigma[0] (tilt / gaze_sigma_tilt) ** gaze_pan_sigma_exponent: neighbours along y are 6.2 pan cells
    # apart at x = 0.4 m (tilt ~0.89 rad) and 3.4 at 0.8 m (~0.61 rad), a ratio of (0.89 / 0.61) ** 1.6 (1.45 is
    # what was measured, below): one width then both interpolates near the robot and keeps the far corners' read-out
    # from mixing in their neighbours.
    # Measured in process (maps of the 10 cm grid, each on a learn-look gain map of its seed; 48 targets between the
    # nodes / 40 on the workspace's border, mean / max error [cm]): the uniform code (a linear tilt axis, widths
    # (2.5, 4.5), exponent 0) 1.46 / 3.03, 1.81 / 4.55 (seed 1), 1.44 / 3.20, 1.85 / 4.95 (seed 4), 1.49 / 3.14,
    # 1.86 / 5.00 (seed 2); this code 1.55 / 2.61, 1.59 / 3.18; 1.57 / 2.84, 1.61 / 3.31; 1.57 / 2.81, 1.67 / 3.51
    # (chosen on seeds 1 and 4, seed 2 held out; the other variants and the demos of four seeds in
    # docs/history.md). Earlier (linear axis, hand space then with 4 cm margin): (2.0, 2.5) and (2.0, 4.0) snap
    # (3.0 / 5.5, 2.5 / 6.2); (3.0, 5.5) 2.4 / 8.0; the looking system's coarser gaze axes with (2.5, 2.5) 2.6 / 7.4.
    gaze_sigma: tuple[float, float] = (2.5, 3.8)
    gaze_sigma_tilt: float = 0.73  # [rad] the tilt at which the pan width is gaze_sigma[0] (x ~ 0.55 m)
    gaze_pan_sigma_exponent: float = 1.45  # 0: one pan width everywhere (the uniform code)
    hand_sigma: float = 2.5
    input_amplitude: float = 7.0
    sigmoid_beta: float = 1.5
    tau_field: float = 0.05
    tau_learn: float = 0.1  # Eq. (2) [s]
    learn_threshold: float = 0.1  # Eq. (2) runs where both outputs exceed this
    # ... and while the learning window's output exceeds this: at rest (~0.001) the map would keep learning, slowly,
    # the gaze and hand of the moment (the initial posture's, the reach's), which pulled read-outs towards them by
    # up to 8 cm once the hand space reached the initial posture (y = -0.40 m).
    learn_gate_floor: float = 0.01
    readout_weight: float = 1.5  # map read-out -> hand target (read-outs between learned nodes peak near 2.5)
    # ... while the reach intention's output exceeds this: at rest (~0.001) it let ~0.4 % of the read-out through,
    # which no peak needs, and the read-out (a product over ~1000 x 1200 weights) is then not computed at all.
    readout_gate_floor: float = 0.01
    goal_amplitude: float = 5.0  # internally generated goal -> hand target
    # Hand target: weak interactions, an input-driven read-out whose centroid averages the mixture (a selective field
    # snaps to the nearest learned node instead of interpolating).
    target_excitation: float = 1.0
    target_inhibition: float = -0.01
    # The hand target is read out (space to rate) where the field's output exceeds this level, weighted by the
    # activation there (brain.rate_code.activation_centroid). The map's read-out drives the field far into
    # saturation (activation up to ~30), and the centroid of the saturated output (the middle of a plateau that
    # spans the neighbouring nodes' hand blobs too) fell short at the workspace's far edge: demo maps, 96 targets of
    # the 5 cm test grid + 32 on the workspace's border and corners, mean / max error 1.67 / 3.73 and 3.01 / 6.82 cm
    # with the output's centroid, 1.43 / 3.06 and 2.04 / 4.68 cm with the activation's.
    target_readout_level: float = 0.3
    boost: float = 3.0  # move hand intention -> hand target (the field's peaks need it)
    saturation: float = 0.03  # Eq. (2) has saturated when max |P (P - W)| is below this
    # A learning act not done after this much robot time has stalled (acts take ~3-4 s): ``Brain.stalled`` says so,
    # and the bus's diagnostics warn. The acts are generated internally, so one that never ends is always a fault
    # (e.g. the hand out of the camera's view); nothing stops the act, which may still end.
    act_stall_s: float = 30.0
    fovea_half: int = 2  # foveal window of the "fixated" check: 2 * fovea_half retina cells per axis
    hand_hue_deg: float = 304.0  # the hand's colour (magenta), the cue while looking at the hand
    hand_cue_gain: float = 1.6  # the hand's cue relative to an object's (the hand covers few retina cells)
    # Reaching for any object: the cue is 1 - a Gaussian this many hue bins wide at the hand's hue. 0.5 keeps the hand
    # (304 deg, split over two bins) below threshold and gives hues 40 deg away (the arc's ends, 262 and 345 deg)
    # 0.99 of the cue; 1.0 gave them 0.7-0.8, and they were never chosen.
    hand_exclusion: float = 0.5
    arm: ArmParams = field(default_factory=ArmParams)


def gaze_axes(p: ReachingParams) -> tuple[Axis, Axis]:
    """The reaching gaze field's axes (pan, tilt)."""
    return p.gaze_pan, p.gaze_tilt


def add_reaching(arch: Architecture, p: ReachingParams | None = None) -> None:
    """Add gaze, hand and hand-target fields and the 4-D map (needs the organisation's nodes)."""
    p = p or ReachingParams()
    gaze = gaze_axes(p)
    G = (gaze[0].cells, gaze[1].cells)
    Hs = (p.hand_x.cells, p.hand_y.cells)
    sig = Logistic(p.sigmoid_beta)
    arch.add(
        GaussInput("reach.gaze_input", G, amplitude=p.input_amplitude, center=(G[0] / 2, G[1] / 2), sigma=p.gaze_sigma)
    )
    arch.add(
        GaussInput(
            "reach.hand_input", Hs, amplitude=p.input_amplitude, center=(Hs[0] / 2, Hs[1] / 2), sigma=p.hand_sigma
        )
    )
    arch.add(GaussInput("reach.goal", Hs, amplitude=0.0, center=(Hs[0] / 2, Hs[1] / 2), sigma=p.hand_sigma))

    # Input-driven fields (weak local excitation, no memory): they follow the body.
    arch.add(Field("reach.gaze", G, tau=p.tau_field, h=-5.0, sigmoid=sig, kernel=Kernel.gauss(1.0, 1.0)))
    arch.connect("reach.gaze_input", "reach.gaze")
    arch.add(Field("reach.hand", Hs, tau=p.tau_field, h=-5.0, sigmoid=sig, kernel=Kernel.gauss(1.0, 1.0)))
    arch.connect("reach.hand_input", "reach.hand")

    arch.add(
        HebbianCoupling(
            "reach.map",
            pre="reach.gaze",
            post="reach.hand",
            tau_learn=p.tau_learn,
            gate="org.learn_window",
            threshold=p.learn_threshold,
            gate_floor=p.learn_gate_floor,
        )
    )

    # The hand target: no memory either, so a new read-out or a new goal replaces the old peak.
    arch.add(
        Field(
            "reach.hand_target",
            Hs,
            tau=p.tau_field,
            h=-5.0,
            sigmoid=sig,
            kernel=Kernel.gauss(p.target_excitation, 2.0),
            global_inhibition=p.target_inhibition,
        )
    )
    arch.connect("reach.map", "reach.hand_target", p.readout_weight, gate="org.reach", gate_floor=p.readout_gate_floor)
    arch.connect("reach.goal", "reach.hand_target", 1.0, gate="org.learn")
    arch.connect("org.move_hand", "reach.hand_target", p.boost)
