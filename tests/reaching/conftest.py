"""One small in-process learning run shared by the reaching tests: learn to look (a short gain adaptation), then
look-and-learn over a 3 x 3 grid of hand goals (10 cm apart) in the middle of the workspace."""

from __future__ import annotations

import pytest

from brain.controller import Brain, BrainConfig
from experiments.learn_look import LearnLookConfig, run_learn_look
from experiments.reach import run_learn
from experiments.rig import InProcessRig

GOALS = [(0.5, -0.1), (0.5, 0.0), (0.5, 0.1), (0.6, 0.1), (0.6, 0.0), (0.6, -0.1), (0.7, -0.1), (0.7, 0.0), (0.7, 0.1)]


@pytest.fixture(scope="session")
def learned_reach(tmp_path_factory):
    """(learn report, maps path, rig) after learning the gaze -> hand map on GOALS."""
    brain = Brain(BrainConfig(seed=3))
    rig = InProcessRig(brain)
    look = run_learn_look(rig, LearnLookConfig(saccades=60, seed=3))
    assert look["summary"]["stopped"] is None, look["summary"]
    folder = tmp_path_factory.mktemp("reach")
    rig.save_maps(folder / "gains.npz")  # the gain map learn-look left (test_learning_acts_leave_the_gain_map...)
    brain.set_learning_goals(GOALS)
    report = run_learn(rig)
    path = folder / "maps.npz"
    rig.save_maps(path)
    return report, path, rig
