"""``lookreach learn`` and ``run_learn`` as runs: learning starts from the robot's initial posture, and an act that
cannot end (the camera does not see the hand) stops the run with a report of where it stood, not a wait of ~33 min."""

from __future__ import annotations

import json

import numpy as np
import pytest

from body import BodyConfig
from brain.controller import Brain, BrainConfig
from brain.maps import load_maps
from experiments import reach
from experiments.reach import LearnConfig, run_learn, stall_text
from experiments.rig import InProcessRig
from lookreach.cli import main


def test_learn_without_gains_learns_from_the_initial_posture(tmp_path, monkeypatch):
    """learn-look leaves the head on its last object; the learning acts start where `learn --gains` starts them,
    on a clear table."""
    tables = []
    reset = InProcessRig.reset

    def recording_reset(self):
        tables.append([o.name for o in self.body.scene.objects])
        reset(self)

    monkeypatch.setattr(InProcessRig, "reset", recording_reset)
    out, report = tmp_path / "m.npz", tmp_path / "r.json"
    argv = ["learn", "--in-process", "--saccades", "3", "--grid", "0.4", "--seed", "2"]
    assert main([*argv, "--out", str(out), "--report", str(report)]) == 0
    assert tables == [[]]  # learn-look's ball taken off before the reset
    doc = json.loads(report.read_text())
    body = BodyConfig()
    assert np.allclose(doc["start"]["head"], body.initial_head, atol=1e-6)
    assert np.allclose(doc["start"]["hand"], body.initial_hand, atol=1e-3)
    assert doc["summary"]["n"] == 4 and doc["summary"]["stalled"] is None
    assert out.is_file()


def test_an_act_whose_hand_the_camera_cannot_see_stalls_and_says_where():
    # The head turned far to the left (+y), the goal at the right front corner: the hand never comes into view.
    rig = InProcessRig(Brain(BrainConfig(seed=1)), body_config=BodyConfig(initial_head=(1.0, 0.9)))
    rig.brain.set_learning_goals([(0.40, -0.30)])
    report = run_learn(rig, LearnConfig(max_act_s=6.0))
    s = report["summary"]
    assert s["n"] == 0 and report["acts"] == []
    stalled = s["stalled"]
    assert stalled["act"] == 0 and stalled["hand_in_view"] is False
    assert 6.0 < stalled["time"] < 6.5  # stopped at the limit (the run began at t = 0), not at max_steps
    assert np.linalg.norm(np.subtract(stalled["hand"], (0.40, -0.30))) < 0.02  # the hand got there; the look did not
    assert "org.move_head" in stalled["nodes_on"]
    text = stall_text(stalled)
    assert "learning act 1 stalled: not done after 6 s" in text and "out of the camera's view" in text


def test_a_stalled_learn_run_writes_its_report_and_leaves_the_maps_alone(learned_reach, tmp_path, monkeypatch, capsys):
    _, maps, _ = learned_reach
    gains = maps.parent / "gains.npz"
    out, report = tmp_path / "m.npz", tmp_path / "r.json"
    out.write_bytes(b"an earlier run's maps")
    monkeypatch.setattr(reach, "LearnConfig", lambda: LearnConfig(max_act_s=0.5))  # every act stalls
    argv = ["learn", "--in-process", "--gains", str(gains), "--grid", "0.4", "--out", str(out), "--report", str(report)]
    assert main(argv) == 1
    err = capsys.readouterr().err
    assert "lookreach learn: learning act 1 stalled: not done after 0.5 s" in err and "maps not written" in err
    assert out.read_bytes() == b"an earlier run's maps"
    assert json.loads(report.read_text())["summary"]["stalled"]["act"] == 0


def test_a_stalled_run_after_learn_look_keeps_its_gain_map(tmp_path, monkeypatch, capsys):
    out, report = tmp_path / "m.npz", tmp_path / "r.json"
    monkeypatch.setattr(reach, "LearnConfig", lambda: LearnConfig(max_act_s=0.5))
    argv = ["learn", "--in-process", "--saccades", "3", "--grid", "0.4", "--out", str(out), "--report", str(report)]
    assert main(argv) == 1
    kept = tmp_path / "m.gains.npz"
    assert f"learn-look's gain map in {kept} (reuse it with --gains)" in capsys.readouterr().err
    assert not out.exists()
    doc = json.loads(report.read_text())
    assert doc["gain_map_kept"] == str(kept) and doc["learn_look_summary"]["n"] == 3
    maps, _ = load_maps(kept)
    assert np.abs(maps["gain_map"]).sum() > 0  # the three saccades' adaptation, not a map of zeros


@pytest.mark.parametrize("in_view", [True, False])
def test_the_stall_text_says_whether_the_hand_was_seen(in_view):
    stalled = {
        "act": 4,
        "after_s": 30.0,
        "hand": [0.4, -0.3],
        "gaze_rad": [0.1, 0.9],
        "hand_in_view": in_view,
        "nodes_on": ["org.learn", "org.move_head"],
    }
    text = stall_text(stalled)
    assert text.startswith("learning act 5 stalled: not done after 30 s of robot time (hand at (0.400, -0.300) m, ")
    assert ("in view;" in text) is in_view and ("out of the camera's view" in text) is not in_view
    assert text.endswith("on: org.learn, org.move_head)")
