"""Autonomous sequences (brain.reaching.sequencing): the memory of reached colours makes every object be reached once
per round, the search node turns the head back to the survey gaze and clears the memory when nothing is left.

One in-process run of six cue-less reaches among three balls placed on the learned grid (tests/reaching/conftest.py),
recorded step by step; the shipped scenes run in ``make demo``.
"""

from __future__ import annotations

import numpy as np
import pytest

from body.scene import SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import hue_bin, hue_of_rgb
from brain.reaching.sequencing import SequencingParams, at_home
from experiments.measure import gaze_error_deg
from experiments.reach import SequenceConfig, run_sequence
from experiments.rig import InProcessRig

BALLS = [
    SceneObject(name, rgb, "sphere", 0.05, pos, stand=0.129)
    for name, rgb, pos in (
        ("yellow", (230, 200, 30), (0.5, -0.1)),
        ("cyan", (30, 200, 220), (0.7, 0.0)),
        ("red", (230, 40, 40), (0.5, 0.1)),
    )
]
REACHES = 6


@pytest.fixture(scope="module")
def sequence(learned_reach):
    _, path, _ = learned_reach
    brain = Brain(BrainConfig(seed=7))
    brain.load_maps(path)
    rig = InProcessRig(brain)
    trace = {"clears": [], "memory_at_reach": [], "hand_at_store": [], "start_hand": rig.obs.hand_pos[:2].copy()}
    step, was = rig.step, {"clear": False, "reach": False, "store": False}

    def recording_step():
        tel = step()
        clear, reach = tel.nodes["seq.clear"] > 0.5, tel.nodes["org.cos_reach"] > 0.5
        store = tel.nodes["seq.store"] > 0.5
        if clear and not was["clear"]:
            trace["clears"].append((tel.time, np.array(tel.peaks["head_q"])))
        if reach and not was["reach"]:
            trace["memory_at_reach"].append(brain.sim.output("seq.reached").copy())
        if store and not was["store"]:
            trace["hand_at_store"].append(np.array(tel.peaks["hand_pos"][:2]))
        was.update(clear=clear, reach=reach, store=store)
        return tel

    rig.step = recording_step
    t0 = rig.step().time
    report = run_sequence(rig, BALLS, SequenceConfig(reaches=REACHES, max_steps=REACHES * 1500))
    times = t0 + np.cumsum([r["time_s"] for r in report["reaches"]])
    return report, trace, times


def test_every_ball_is_reached_once_per_round(sequence):
    report, _, _ = sequence
    order = [r["nearest"] for r in report["reaches"]]
    assert len(order) == REACHES, order
    assert sorted(order[:3]) == sorted(order[3:]) == sorted(b.name for b in BALLS), order
    # each reach ends clearly at one ball (the balls are >= 20 cm apart; precision itself is tested elsewhere, on
    # maps learned with more saccades than this fixture's)
    assert max(r["error_m"] for r in report["reaches"]) < 0.08


def test_the_memory_holds_the_reached_colours_and_nothing_else(sequence):
    report, trace, _ = sequence
    bins = {b.name: hue_bin(hue_of_rgb(b.colour), 16) for b in BALLS}
    seen: set[str] = set()
    for k, memory in enumerate(trace["memory_at_reach"][:3]):
        seen.add(report["reaches"][k]["nearest"])
        on = set(np.flatnonzero(memory > 0.5))
        # each reached colour holds the bin its hue falls in (or the next one), no other colour holds a bin
        for name, b in bins.items():
            held = on & {int(np.floor(b)) % 16, int(np.ceil(b)) % 16}
            assert bool(held) == (name in seen), (k, name, sorted(on))
        assert len(on) <= 2 * len(seen)


def test_the_search_returns_the_gaze_and_clears_the_memory_once_between_rounds(sequence):
    _, trace, times = sequence
    clears = trace["clears"]
    assert len(clears) == 1, [t for t, _ in clears]
    t, head = clears[0]
    assert times[2] < t < times[3]
    # the head was back at the survey gaze when the memory was cleared
    assert np.allclose(head, SequencingParams().home_gaze, atol=0.05), head
    # and the round after it starts from an empty memory: one colour held at the fourth reach
    fourth = trace["memory_at_reach"][3]
    assert 1 <= np.count_nonzero(fourth > 0.5) <= 2


def test_the_hand_is_back_home_before_every_choice(sequence):
    """After a reach the hand returns to where it began (a hand left on the object just reached can hide another
    object from the camera): every object is chosen, and its colour stored, with the hand at home."""
    _, trace, _ = sequence
    stores = trace["hand_at_store"]
    assert len(stores) >= REACHES, len(stores)
    tolerance = SequencingParams().hand_tolerance
    for k, hand in enumerate(stores):
        assert np.hypot(*(hand - trace["start_hand"])) < tolerance + 0.005, (k, hand, trace["start_hand"])


def test_at_home_needs_the_head_and_the_hand():
    p = SequencingParams()
    home = np.array([0.55, -0.40])
    assert at_home(p, np.array(p.home_gaze), home + 0.01, home)
    assert not at_home(p, np.array(p.home_gaze), home + 0.05, home)  # the hand still on its way
    assert not at_home(p, np.array(p.home_gaze) + 0.1, home, home)  # the head still on its way
    assert at_home(p, np.array(p.home_gaze), None, None)  # no hand home given: the head alone


def _blank_observation(brain: Brain):
    """A black retina image, the head and hand in the initial posture."""
    from fmu.variables import retina_of
    from lookreach.interfaces import Observation

    retina = retina_of(brain.config)
    zeros = np.zeros(retina.shape, np.uint8)
    return Observation(
        0.0, zeros, retina.intrinsics(np.pi / 3), np.array([0.0, 0.9]), np.zeros(7), np.array([0.55, -0.4, 0.15])
    )


def test_the_colour_memory_reads_where_the_error_field_selected_the_target():
    """seq.fovea follows the post-saccadic target (centre + error) within the selection radius, and sits at the
    image centre without one or beyond it."""
    from brain.reaching.sequencing import store_centre

    centre = np.array([31.5, 23.5])
    radius = SequencingParams().selection_radius
    assert store_centre(np.array([3.0, -2.0]), centre, radius) == (34.5, 21.5, 0.0)
    assert store_centre(np.array([np.nan, np.nan]), centre, radius) == (31.5, 23.5, 0.0)
    assert store_centre(np.array([6.0, -3.0]), centre, radius) == (31.5, 23.5, 0.0)  # beyond: where the gaze is
    assert store_centre(np.array([6.0, -3.0]), centre) == (37.5, 20.5, 0.0)  # no radius: any selection

    brain = Brain(BrainConfig(seed=0))
    brain.set_mode("reach", None)  # no cue: a sequence
    obs = _blank_observation(brain)

    def peak_of_store_pattern():
        pattern = brain.sim.output("seq.fovea")[..., 0]
        return np.unravel_index(int(np.argmax(pattern)), pattern.shape)

    brain.looking.error = np.array([3.0, -2.0])  # as after a saccade that left its target off the image centre
    brain.step(obs)
    assert peak_of_store_pattern() in {(34, 21), (35, 21), (34, 22), (35, 22)}
    brain.step(obs)  # no saccade in a blank image: no error, the pattern back at the centre
    assert peak_of_store_pattern() in {(31, 23), (32, 23), (31, 24), (32, 24)}


def test_a_reset_brain_returns_its_hand_as_a_new_one_does():
    brain = Brain(BrainConfig(seed=0))
    fresh = brain.snapshot()
    brain._return.phi, brain._hand_home = 1.5, np.array([0.6, 0.1])
    brain.reset()
    after = brain.snapshot()
    assert after["return_phi"] == fresh["return_phi"] == 0.0
    assert after["hand_home"] is None


# A saccade that lands beside its target, on another object: the naive gains (no learned gain map) take a saccade
# about half way, and the small ball lies where a saccade to the big one from the survey gaze lands. The big one's
# hue is a bin's centre (180 deg), so that the colour choice (seq.colour) takes it first: its whole colour in one bin
# against 78 % of the small one's. Once the saccade has landed on the small ball, the choice lets go (seq.missed).
NEAR = SceneObject("near", (230, 200, 30), "sphere", 0.035, (0.55, 0.08), stand=0.129)
FAR = SceneObject("far", (30, 220, 220), "sphere", 0.07, (0.70, 0.20), stand=0.129)


@pytest.fixture(scope="module")
def neighbour_landing():
    """The first saccade of a sequence among NEAR and FAR, from the survey gaze: which ball it aims at, the gaze
    error to each ball [deg] when it lands, when "move head" is satisfied and when the fixation ends, and the hue bins
    the colour memory holds after its store."""
    brain = Brain(BrainConfig(seed=0))
    rig = InProcessRig(brain)
    kin = rig.kinematics
    for ball in (NEAR, FAR):
        rig.add(ball)
    rig.set_mode("reach", None)
    centre = brain.looking.centre
    cells_per_pixel = brain.looking.p.retina.shape[0] / rig.obs.image.shape[1]
    events: dict = {}
    nodes = {"trigger": "look.trigger", "done": "look.sbg_done", "cos": "org.cos_move_head", "eof": "look.eof"}
    was = dict.fromkeys([*nodes, "store"], False)
    for _ in range(800):
        tel = rig.step()
        head = np.array(tel.peaks["head_q"])
        on = {k: tel.nodes[n] > 0.5 for k, n in nodes.items()} | {"store": tel.nodes["seq.store"] > 0.5}
        if on["trigger"] and not was["trigger"] and "aimed" not in events:
            # which ball the first saccade aims at: the one whose image is nearest the target offset
            offsets = {b.name: kin.project(b.centre) * cells_per_pixel - centre for b in (NEAR, FAR)}
            events["aimed"] = min(offsets, key=lambda n: np.hypot(*(offsets[n] - brain.looking.target_offset)))
        for key in ("done", "cos", "eof"):
            if on[key] and not was[key] and key not in events:
                events[key] = {b.name: gaze_error_deg(kin, head, b.centre) for b in (NEAR, FAR)}
        if was["store"] and not on["store"] and "stored" not in events:
            events["stored"] = set(np.flatnonzero(brain.sim.output("seq.reached") > 0.5))
        was = on
        if {"stored", "eof"} <= set(events):
            break
    return events


def test_a_saccade_lands_on_the_ball_in_front_of_its_target(neighbour_landing):
    """The premise of the two tests below: the saccade to FAR lands on NEAR."""
    ev = neighbour_landing
    assert ev.get("aimed") == "far" and "done" in ev, ev
    assert ev["done"]["near"] < 2.5 < ev["done"]["far"], ev


def test_the_colour_stored_is_the_one_the_gaze_rests_on_when_a_saccade_lands_on_a_neighbour(neighbour_landing):
    """What "move head" is satisfied with, the object in the fovea, is the object whose colour the memory keeps: the
    hand goes where the gaze rests, so storing the saccade's intended target instead marks an object reached that was
    not (one arc object then never chosen, another reached twice)."""
    ev = neighbour_landing
    assert "cos" in ev and ev.get("stored"), ev
    looked_at = min(ev["cos"], key=ev["cos"].get)
    assert ev["cos"][looked_at] < 2.5, ev
    bins = {b.name: hue_bin(hue_of_rgb(b.colour), 16) for b in (NEAR, FAR)}
    held = {name for name, b in bins.items() if ev["stored"] & {int(np.floor(b)) % 16, int(np.ceil(b)) % 16}}
    assert held == {looked_at}, (ev, bins)


def test_the_gaze_is_centred_on_the_neighbour_it_landed_on(neighbour_landing):
    """The intended target is beyond the fixation correction's basin; the correction centres the ball the gaze rests
    on instead, before the fixation ends (the hand goes where the gaze rests: a gaze left 2 cm off a ball took a
    reach 4.5 cm off it)."""
    ev = neighbour_landing
    assert "eof" in ev, ev
    assert ev["eof"]["near"] < 0.6 and ev["eof"]["near"] < 0.5 * ev["done"]["near"], ev


def test_a_sequence_left_while_the_hand_goes_home_lets_that_movement_come_to_rest():
    """The return home is Eq. (3) with its own speed: leaving the sequence mid-way (another mode) must not cut the
    hand's velocity to zero in one period, but let it relax to rest (tau_speed), and then command exactly zero."""
    brain = Brain(BrainConfig(seed=0, latency=0))
    brain.set_mode("reach", None)  # a sequence
    obs = _blank_observation(brain)
    brain._return.phi, brain._return.speed = 0.5, 0.2  # as on its way home at 0.2 m/s
    brain.set_mode("idle")
    arm = brain.config.reaching.arm
    speeds = [float(np.linalg.norm(brain.step(obs)[0].hand_velocity)) for _ in range(100)]
    assert speeds[0] == pytest.approx(0.2 * np.exp(-brain.config.dt / arm.tau_speed), rel=1e-9)
    assert all(b < a for a, b in zip(speeds[:40], speeds[1:41], strict=True))  # relaxing, no jump
    assert speeds[-1] == 0.0


def test_a_sequence_that_runs_out_of_robot_time_says_so():
    """Without a learned map the brain never completes a reach: the report must not look like a finished run."""
    report = run_sequence(InProcessRig(Brain(BrainConfig())), BALLS, SequenceConfig(reaches=3, max_steps=200))
    s = report["summary"]
    assert s["n"] == 0 and s["never_nearest"] == ["yellow", "cyan", "red"]
    assert s["stopped"] == "no reach in the sequence's limit of 200 steps (2 s of robot time)"  # 200 x 10 ms


def test_the_sequence_command_exits_1_when_it_stops_short(tmp_path, capsys, monkeypatch):
    import functools
    import json

    import experiments.cli
    import experiments.reach
    from lookreach.cli import main
    from tests.reaching.test_cli import _maps_file

    maps = _maps_file(tmp_path / "m.npz", "learned")
    monkeypatch.setattr(experiments.reach, "SequenceConfig", functools.partial(SequenceConfig, max_steps=100))
    monkeypatch.setattr(experiments.cli, "_brain_rig", lambda *a, **k: InProcessRig(Brain(BrainConfig())))
    report = tmp_path / "s.json"
    argv = ["sequence", "--scene", "three", "--maps", str(maps), "--report", str(report), "--reaches", "3"]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "lookreach sequence: stopped: no reach in the sequence's limit of 100 steps" in err
    assert json.loads(report.read_text())["summary"]["stopped"].startswith("no reach")
