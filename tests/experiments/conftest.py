"""A learned gain map, made once per test session by a small in-process learn-look run (shared by the tests)."""

from __future__ import annotations

import pytest

from brain.controller import Brain, BrainConfig
from experiments.learn_look import LearnLookConfig, run_learn_look
from experiments.rig import InProcessRig

SACCADES = 300


@pytest.fixture(scope="session")
def learned(tmp_path_factory):
    """(report, maps path) of a learn-look run from naive gains."""
    rig = InProcessRig(Brain(BrainConfig(seed=3)))
    report = run_learn_look(rig, LearnLookConfig(saccades=SACCADES, seed=3))
    path = tmp_path_factory.mktemp("maps") / "gains.npz"
    rig.save_maps(path)
    return report, path
