"""Learning to look: saccade adaptation converges; predictions, memory saccades and colour selection work."""

from __future__ import annotations

import json

import numpy as np
import pytest

from body import SceneObject
from body.scene import NAMED_COLOURS
from brain.controller import Brain, BrainConfig
from brain.perception import hue_of_rgb
from experiments.measure import gaze_error_deg
from experiments.rig import InProcessRig
from tests.experiments.conftest import SACCADES

# The shared learn-look run (300 saccades, ~200 s alone on the 2-core machine) is set up inside the first test's
# time budget; with another job on the cores it took over the default 300 s.
pytestmark = pytest.mark.timeout(600)


def test_post_saccadic_error_falls_below_one_degree_from_a_clearly_larger_start(learned):
    report, _ = learned
    s = report["summary"]
    assert s["n"] == SACCADES
    assert s["final_median_error_deg"] < 1.0
    assert s["initial_median_error_deg"] > 2.0 * s["final_median_error_deg"]


def test_predicted_gaze_matches_reached_gaze(learned):
    report, _ = learned
    assert report["summary"]["median_prediction_error_deg"] < 1.0


def test_gain_map_learned_the_pan_tilt_coupling_it_was_not_given(learned):
    from brain.maps import load_maps

    _, path = learned
    maps, meta = load_maps(path)
    W = maps["gain_map"]
    naive = meta["looking"]["naive_gains"]
    assert np.max(np.abs(W[0, 1])) > 0.05 * abs(naive[0]) or np.max(np.abs(W[1, 0])) > 0.05 * abs(naive[1])
    # pan gains grew (the naive map is half of what a tilted head needs)
    assert np.max(np.abs(W[0, 0])) > 1.5 * abs(naive[0])


def _rig_with(maps, seed=0):
    brain = Brain(BrainConfig(seed=seed))
    if maps is not None:
        brain.load_maps(maps)
    return InProcessRig(brain)


def _run_until_saccade(rig, steps=500, on_trigger=None):
    triggered = False
    for _ in range(steps):
        tel = rig.step()
        if not triggered and tel.nodes["look.trigger"] > 0.5:
            triggered = True
            if on_trigger:
                on_trigger()
        if tel.counters["look.saccades"] >= 1:
            return tel
    raise AssertionError("no saccade happened")


def test_memory_saccade_goes_where_the_object_was(learned):
    _, maps = learned
    rig = _rig_with(maps)
    where = np.array([0.72, -0.16, 0.025])
    rig.add(SceneObject("flash", "red", "sphere", 0.05, tuple(where[:2])))
    rig.set_mode("look", hue_of_rgb(NAMED_COLOURS["red"]))
    start = gaze_error_deg(rig.kinematics, rig.obs.head_q, where)
    # The object disappears when the saccade is triggered, before the burst: the saccade runs on memory.
    tel = _run_until_saccade(rig, on_trigger=lambda: rig.remove("flash"))
    assert "flash" not in rig.body.scene
    assert start > 8.0
    assert gaze_error_deg(rig.kinematics, tel.peaks["head_q"], where) < 2.0


def test_saccade_to_the_cued_colour_among_several(learned):
    _, maps = learned
    objects = {"red": (0.50, 0.20), "green": (0.70, -0.20), "blue": (0.75, 0.15), "yellow": (0.45, -0.15)}
    for colour in ("green", "yellow"):
        rig = _rig_with(maps)
        for name, (x, y) in objects.items():
            rig.add(SceneObject(name, name, "sphere", 0.05, (x, y)))
        rig.set_mode("look", hue_of_rgb(NAMED_COLOURS[colour]))
        tel = _run_until_saccade(rig)
        errors = {n: gaze_error_deg(rig.kinematics, tel.peaks["head_q"], (*p, 0.025)) for n, p in objects.items()}
        assert min(errors, key=errors.get) == colour
        assert errors[colour] < 2.0


def test_free_looking_visits_different_objects_in_turn(learned):
    _, maps = learned
    objects = {"red": (0.50, 0.20), "green": (0.72, -0.18), "blue": (0.62, 0.02)}
    rig = _rig_with(maps)
    for name, (x, y) in objects.items():
        rig.add(SceneObject(name, name, "sphere", 0.05, (x, y)))
    rig.set_mode("look", None)  # no colour cue: every salient object competes
    visited, seen = [], 0
    for _ in range(3000):
        tel = rig.step()
        if tel.counters["look.saccades"] > seen:
            seen = tel.counters["look.saccades"]
            err = {n: gaze_error_deg(rig.kinematics, tel.peaks["head_q"], (*p, 0.025)) for n, p in objects.items()}
            err["hand"] = gaze_error_deg(rig.kinematics, tel.peaks["head_q"], rig.obs.hand_pos)  # salient too
            visited.append(min(err, key=err.get))
        if len(visited) >= 5:
            break
    assert len(visited) >= 5
    assert all(a != b for a, b in zip(visited, visited[1:], strict=False)), visited
    assert len(set(visited)) >= 2


def test_the_object_is_placed_clear_of_the_scenes_distractors():
    """learn-look with a scene: every random placement misses the objects that stay on the table."""
    from body import Scene
    from body.overlap import OVERLAP_TOLERANCE, overlap
    from experiments.learn_look import OBJECT, LearnLookConfig, _place

    def boxes(centres, size):
        return tuple(SceneObject(f"box{i}", "blue", "box", (size, size, 0.05), c) for i, c in enumerate(centres))

    class TableRig:  # the rig's scene edits only
        def __init__(self, objects):
            self.scene = Scene.of(objects)

        def add(self, obj):
            self.scene.add(obj)

        def remove(self, name):
            self.scene.remove(name)

    cfg = LearnLookConfig()
    distractors = boxes([(0.5, -0.15), (0.5, 0.15), (0.7, -0.15), (0.7, 0.15), (0.6, 0.0)], 0.15)
    rig, rng = TableRig(distractors), np.random.default_rng(4)
    places = [_place(rig, rng, cfg, distractors, first=k == 0) for k in range(200)]

    def hit(p):
        ball = SceneObject(OBJECT, cfg.colour, "sphere", cfg.size, (float(p[0]), float(p[1])))
        return any(overlap(ball, d) > OVERLAP_TOLERANCE for d in distractors)

    assert not any(hit(p) for p in places)
    assert len({tuple(p[:2]) for p in places}) == 200  # new places, not one safe spot
    (x0, x1), (y0, y1) = cfg.workspace
    free = np.random.default_rng(4).uniform((x0, y0), (x1, y1), (200, 2))
    assert sum(map(hit, free)) > 60  # the boxes are in the way of many a draw
    # four touching boxes 30 cm wide that cover the workspace: no place left, said so (not an endless loop)
    full = boxes([(0.45, -0.15), (0.45, 0.15), (0.75, -0.15), (0.75, 0.15)], 0.30)
    with pytest.raises(ValueError, match="no place in the workspace clear of the scene's 4 objects"):
        _place(TableRig(full), rng, cfg, full, first=True)


def test_the_full_run_says_it_was_not_stopped(learned):
    report, _ = learned
    assert report["summary"]["stopped"] is None


@pytest.mark.parametrize("command", ["learn-look", "learn"])
def test_a_learn_look_that_runs_out_of_robot_time_says_so_and_writes_no_maps(tmp_path, monkeypatch, capsys, command):
    """Out of robot time before the first saccade: the figures' code met a summary without numbers (a KeyError
    traceback), and a gain map adapted over too few saccades would have been written for a later run to reuse."""
    from dataclasses import replace

    import experiments.learn_look as learn_look
    from lookreach.cli import main

    real = learn_look.LearnLookConfig
    monkeypatch.setattr(
        learn_look, "LearnLookConfig", lambda **kw: replace(real(**kw), max_steps=40)
    )  # 0.4 s of robot time
    report = tmp_path / "r.json"
    out = tmp_path / ("looking" if command == "learn-look" else "maps.npz")
    assert main([command, "--saccades", "3", "--report", str(report), "--out", str(out), "--in-process"]) == 1
    err = capsys.readouterr().err
    assert "stopped: 0 of 3 saccades in the limit of 40 steps (0 s of robot time)" in err
    assert ("gain map not written" if command == "learn-look" else "no learning, maps not written") in err
    doc = json.loads(report.read_text())
    summary = doc["summary"] if command == "learn-look" else doc["learn_look_summary"]
    assert summary == {"n": 0, "stopped": "0 of 3 saccades in the limit of 40 steps (0 s of robot time)"}
    assert not (tmp_path / "looking" / "gains.npz").exists() and not (tmp_path / "maps.npz").exists()
