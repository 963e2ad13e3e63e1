"""The co-simulation master (FMU + Body) reproduces the in-process Brain + Body run."""

from __future__ import annotations

import numpy as np
import pytest

from body import Body, BodyConfig, load_scene
from brain.controller import Brain, BrainConfig
from fmu.master import FmuController, run_loop

STEPS = 200


@pytest.fixture(scope="module")
def body():
    return Body(BodyConfig(), scene=load_scene("one"))


@pytest.fixture(scope="module")
def in_process(body):
    brain = Brain(BrainConfig(dt=body.config.dt, seed=0))
    brain.set_mode("look")
    return run_loop(brain, body, STEPS)


def test_master_gives_the_head_trajectory_of_the_in_process_brain(fmu2, body, in_process):
    with FmuController(fmu2, dt=body.config.dt, mode="look") as brain:
        run = run_loop(brain, body, STEPS)
        # the unit went through a reset and runs the same again
        brain.reset()
        rerun = run_loop(brain, body, STEPS)
    ref = in_process
    # the run is a real look: a saccade moved the head by more than 0.05 rad
    assert np.abs(ref.head_q - ref.head_q[0]).max() > 0.05
    assert ref.nodes["look.ebn"].max() > 0.9
    for got in (run, rerun):
        np.testing.assert_allclose(got.head_q, ref.head_q, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got.head_velocity, ref.head_velocity, rtol=0, atol=1e-9)
        np.testing.assert_allclose(got.hand_pos, ref.hand_pos, rtol=0, atol=1e-9)
        for name, values in ref.nodes.items():
            np.testing.assert_allclose(got.nodes[name], values, rtol=0, atol=1e-9, err_msg=name)


def test_master_runs_the_learn_mode_as_the_in_process_brain(fmu2, body):
    """Mode 2 (learn): the look-and-learn network moves the hand to its first goal; unit and in-process brain agree."""
    brain = Brain(BrainConfig(dt=body.config.dt, seed=0))
    brain.set_mode("learn")
    ref = run_loop(brain, body, 150)
    with FmuController(fmu2, dt=body.config.dt, mode="learn") as unit:
        got = run_loop(unit, body, 150)
    assert np.hypot(*(ref.hand_pos[-1, :2] - ref.hand_pos[0, :2])) > 0.02  # the hand moved
    assert ref.nodes["org.move_hand"].max() > 0.5
    np.testing.assert_allclose(got.hand_pos, ref.hand_pos, rtol=0, atol=1e-9)
    np.testing.assert_allclose(got.hand_velocity, ref.hand_velocity, rtol=0, atol=1e-9)


def test_a_unit_that_refuses_its_parameters_leaves_no_unzipped_folder_behind(fmu2, monkeypatch):
    import os

    import fmpy

    unzipped = []

    def extract(path, *args, **kwargs):
        unzipped.append(real_extract(path, *args, **kwargs))
        return unzipped[-1]

    real_extract = fmpy.extract
    monkeypatch.setattr(fmpy, "extract", extract)
    with pytest.raises(Exception, match="fmi2SetReal failed"):
        FmuController(fmu2, dt=0.01, parameters={"dt": -1.0})
    assert len(unzipped) == 1 and not os.path.exists(unzipped[0])
