"""Look-and-learn (Fig. 4b, Fig. 7), reaching after learning (Figs. 6, 8), and the maps file with the 4-D coupling."""

from __future__ import annotations

import numpy as np
import pytest

from brain.controller import Brain, BrainConfig, make_brain
from brain.maps import MapsError, load_maps, save_maps
from experiments.reach import (
    FIXATION_TOLERANCE_M,
    HAND_GAZE_HEIGHT,
    ReachConfig,
    act_phases,
    fixation_error_m,
    run_reach,
)
from experiments.rig import InProcessRig
from tests.reaching.conftest import GOALS

# The paper's Fig. 6 reports below 5 cm everywhere after learning on the whole 10 cm grid. This test learns only a
# 3 x 3 grid after a short gain adaptation (60 saccades), so it allows each reach 7 cm and their mean 5 cm; a brain
# that does not use the map is off by tens of centimetres (the hand starts 40 cm away).
ERROR_BOUND_M = 0.07
MEAN_ERROR_BOUND_M = 0.05


def test_every_learning_act_runs_move_hand_then_look_then_learn_then_the_next_act(learned_reach):
    report, _, _ = learned_reach
    assert report["summary"]["n"] == len(GOALS)
    phases = act_phases(report["trace"])
    assert len(phases) >= len(GOALS)
    for ph in phases[: len(GOALS)]:
        assert ph["move_hand_on"] < ph["move_head_on"] < ph["learn_window_on"] < ph["cos_learn_on"]
        assert ph["move_hand_off"] <= ph["move_head_on"]  # "hand first": the head waits for the hand
        assert ph["move_head_off"] <= ph["learn_window_on"] + 0.05  # learning starts when the look is done
    starts = [ph["start"] for ph in phases]
    for ph, nxt in zip(phases[: len(GOALS) - 1], starts[1:], strict=False):
        assert ph["cos_learn_on"] < nxt  # the next act begins after the learning CoS


def test_the_hand_went_to_each_goal_in_order_and_the_gaze_followed_it(learned_reach):
    report, _, _ = learned_reach
    for act, goal in zip(report["acts"], GOALS, strict=True):
        assert np.allclose(act["goal"], goal)
        assert np.linalg.norm(np.subtract(act["hand"], goal)) < 0.02
        assert act["window_steps"] > 0
    pans = [a["gaze_rad"][0] for a in report["acts"]]
    # the goals sweep y back and forth: the head's pan follows (base_link +y is to the robot's left)
    assert np.sign(pans[2] - pans[0]) == -np.sign(pans[5] - pans[3])


def test_the_hand_moves_within_the_bodys_acceleration_limit_while_learning(learned_reach):
    _, _, rig = learned_reach
    assert rig.body.clamped["hand_accel"] == 0 and rig.body.clamped["hand_speed"] == 0


def test_each_act_measures_how_far_its_gaze_was_from_the_hand(learned_reach):
    """The fixation figure of every act is the robot model's geometry (optical axis against the hand), and a short
    gain adaptation still fixates each hand well within the tolerance (a gaze elsewhere would be tens of cm off)."""
    report, _, rig = learned_reach
    fix = [a["fixation_error_m"] for a in report["acts"]]
    assert all(e is not None and 0 <= e < FIXATION_TOLERANCE_M for e in fix), fix
    s = report["summary"]
    assert s["acts_fixated"] == len(GOALS) and s["max_fixation_error_m"] == max(fix)
    # the same measure on the last window sample of each act, recomputed here from the act's hand and gaze
    last = [fixation_error_m(rig.kinematics, [(a["hand"], a["gaze_rad"], None)]) for a in report["acts"]]
    assert np.median(np.abs(np.subtract(last, fix))) < 0.01


def test_the_fixation_measure_is_the_gaze_line_against_the_hand():
    from body.kinematics import Kinematics
    from experiments.rig import default_intrinsics

    kin = Kinematics(default_intrinsics())
    hand = (0.7, -0.2)
    head = kin.look_at((*hand, HAND_GAZE_HEIGHT), head_q0=(0.0, 0.8))
    assert fixation_error_m(kin, [(hand, head, None)]) < 1e-4
    assert fixation_error_m(kin, [((0.7, -0.17), head, None)]) == pytest.approx(0.03, abs=1e-4)
    # the median over a window: one stray sample does not decide it
    window = [(hand, head, None)] * 4 + [((0.9, 0.2), head, None)]
    assert fixation_error_m(kin, window) < 1e-4
    assert fixation_error_m(kin, []) is None
    assert fixation_error_m(kin, [(hand, (0.0, -0.5), None)]) is None  # looking up: the gaze never meets the plane


def test_reaching_between_the_learned_nodes_lands_within_the_bound(learned_reach):
    _, path, _ = learned_reach
    brain = Brain(BrainConfig(seed=5))
    brain.load_maps(path)
    rig = InProcessRig(brain)
    targets = ((0.55, 0.05), (0.65, -0.05), (0.6, 0.0))
    report = run_reach(rig, ReachConfig(targets=targets))
    assert report["summary"]["reached"] == len(targets)
    errors = [r["error_m"] for r in report["targets"]]
    assert max(errors) < ERROR_BOUND_M, errors
    assert np.mean(errors) < MEAN_ERROR_BOUND_M, errors
    # The arm's speed dynamics start and stop each reach smoothly: the body's acceleration limit never acts on it.
    assert rig.body.clamped["hand_accel"] == 0 and rig.body.clamped["hand_speed"] == 0
    # the gaze went to the object, not somewhere else: its table point is beyond the object along the line of sight
    for r in report["targets"]:
        g, t = np.array(r["gaze_on_table"]), np.array([r["target"]["x"], r["target"]["y"]])
        assert np.linalg.norm(g[1] - t[1]) < 0.05


def test_an_object_already_in_the_fovea_is_reached_without_a_saccade(learned_reach):
    """The target field's foveal inhibition never selects what the gaze is on: "move head" is then satisfied by the
    cue in the innermost foveal cells (no gaze shift), and the reach goes on."""
    from body import BodyConfig
    from body.kinematics import Kinematics
    from experiments.reach import HAND_GAZE_HEIGHT
    from experiments.rig import default_intrinsics

    _, path, _ = learned_reach
    target = (0.6, 0.0)
    head = Kinematics(default_intrinsics()).look_at((*target, HAND_GAZE_HEIGHT), head_q0=(0.0, 0.8))
    brain = Brain(BrainConfig(seed=5))
    brain.load_maps(path)
    rig = InProcessRig(brain, body_config=BodyConfig(initial_head=tuple(head)))
    report = run_reach(rig, ReachConfig(targets=(target,), max_steps_per_target=1500))
    r = report["targets"][0]
    assert r["reached"], r
    assert np.abs(np.subtract(r["gaze_rad"], head)).max() < 0.03  # the head stayed (a saccade would move it)
    assert r["error_m"] < ERROR_BOUND_M


def test_an_unlearned_map_does_not_reach(tmp_path):
    rig = InProcessRig(Brain(BrainConfig(seed=5)))
    report = run_reach(rig, ReachConfig(targets=((0.6, 0.0),), max_steps_per_target=600))
    assert report["summary"]["reached"] == 0


def test_maps_round_trip_with_the_coupling(learned_reach, tmp_path):
    _, path, rig = learned_reach
    maps, meta = load_maps(path)
    W = maps["reach_map"]
    assert W.ndim == 4 and W.max() > 0.5
    assert meta["reaching"]["axes"] == ["pan", "tilt", "x_hand", "y_hand"]
    fresh = Brain(BrainConfig(seed=9))
    assert fresh.sim.weights("reach.map").max() == 0.0
    fresh.load_maps(path)
    assert np.array_equal(fresh.sim.weights("reach.map"), W)
    assert np.array_equal(fresh.looking.gain.W, maps["gain_map"])
    # a gain-map-only file (learn-look's) keeps the coupling as it is
    only_gains = save_maps(tmp_path / "gains.npz", {"gain_map": maps["gain_map"]}, {"looking": meta["looking"]})
    fresh.load_maps(only_gains)
    assert np.array_equal(fresh.sim.weights("reach.map"), W)
    # a coupling of another shape is refused
    architecture = {"looking": meta["looking"], "reaching": meta["reaching"]}
    bad = save_maps(tmp_path / "bad.npz", {"gain_map": maps["gain_map"], "reach_map": W[:, :, :-1]}, architecture)
    with pytest.raises(MapsError, match="reach_map"):
        fresh.load_maps(bad)

    def learned_with(name: str, **reaching):
        """The learned maps in a file whose metadata says they were learned with other reaching parameters."""
        meta_out = {"looking": meta["looking"], "reaching": {**meta["reaching"], **reaching}}
        return save_maps(tmp_path / name, {"gain_map": maps["gain_map"], "reach_map": W}, meta_out)

    # a coupling of the right shape learned over other gaze axes is refused too (same cells, other meaning) ...
    cases = [
        ("moved.npz", "gaze axes", {"gaze_axes": [[-0.7, 0.7, W.shape[0]], [0.5, 1.05, W.shape[1]]]}),
        # ... over the same range and cells on the other scale (a linear axis for a log one, or back) ...
        (
            "rescaled.npz",
            "gaze axes",
            {"gaze_axes": [a[:3] if len(a) > 3 else [*a, "log"] for a in meta["reaching"]["gaze_axes"]]},
        ),
        # ... or with other widths of the gaze input
        ("rewidth.npz", "gaze code", {"gaze_code": {**meta["reaching"]["gaze_code"], "sigma": [3.0, 4.5]}}),
    ]
    for name, message, changes in cases:
        with pytest.raises(MapsError, match=message):
            fresh.load_maps(learned_with(name, **changes))
    rescaled = tmp_path / "rescaled.npz"
    # the gain map alone (learn --gains) is taken from any of them; the coupling stays as it was
    naive = Brain(BrainConfig(seed=9))
    naive.load_maps(rescaled, reach=False)
    assert np.array_equal(naive.looking.gain.W, maps["gain_map"])
    assert naive.sim.weights("reach.map").max() == 0.0
    over_the_bus = make_brain(gains=str(rescaled))  # the brain process of `lookreach learn --gains`
    assert np.array_equal(over_the_bus.looking.gain.W, maps["gain_map"])
    assert over_the_bus.sim.weights("reach.map").max() == 0.0


def test_learning_acts_leave_the_gain_map_as_learn_look_left_it(learned_reach):
    """Saccades to the own hand do not teach the gain map (brain.controller.Brain.set_mode: its measured error
    drifted while the fixation correction turned the head)."""
    report, path, _ = learned_reach
    learned, _ = load_maps(path)
    before, _ = load_maps(path.parent / "gains.npz")
    assert all(act["window_steps"] > 0 for act in report["acts"])  # every act looked at the hand
    assert np.array_equal(learned["gain_map"], before["gain_map"])


def test_reaching_for_any_object_leaves_the_gain_map_as_it_was(learned_reach):
    """Without a colour cue the percept nearest the fovea after a saccade may be another object: the gain map must
    not learn from it (a sequence of cue-less reaches used to halve some of its gains)."""
    from body import load_scene
    from experiments.reach import SequenceConfig, run_sequence

    _, path, _ = learned_reach
    brain = Brain(BrainConfig(seed=5))
    brain.load_maps(path)
    before = brain.looking.gain.W.copy()
    report = run_sequence(InProcessRig(brain), load_scene("three").objects, SequenceConfig(reaches=2, max_steps=1500))
    assert brain.looking.saccades >= 2 and report["summary"]["n"] >= 1  # saccades happened, so it could have learned
    assert np.array_equal(brain.looking.gain.W, before)
