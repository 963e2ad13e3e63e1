"""The fixation correction (looking node ``centre``): in the tasks of Fig. 4 the gaze is pulled onto the target after
each saccade, so a landing error shrinks before the fixation ends; free looking keeps its landings.

The saccades here are made inaccurate on purpose (naive gains at 0.9 of the true ones, where the default is 0.5):
each lands short; the regime to see is what the gaze does between landing and end of fixation, measured from the
body's state (the angle between the optical axis and the ball), not from the brain's read-outs.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from body.scene import SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import hue_of_rgb
from experiments.measure import gaze_error_deg
from experiments.rig import InProcessRig

BALL = SceneObject("ball", (230, 40, 40), "sphere", 0.05, (0.6, 0.18), stand=0.129)


def _fixations(mode: str, centring_rate: float | None = None, steps: int = 400) -> list[tuple[float, float]]:
    """(gaze error at landing, at the end of that fixation) [deg] of every saccade in ``steps`` control periods."""
    config = BrainConfig(seed=5)
    looking = dataclasses.replace(config.looking, naive_gain_factor=0.9)
    if centring_rate is not None:
        looking = dataclasses.replace(looking, centring_rate=centring_rate)
    brain = Brain(dataclasses.replace(config, looking=looking))
    rig = InProcessRig(brain)
    rig.add(BALL)
    rig.set_mode(mode, hue_of_rgb(BALL.colour))
    kin = rig.kinematics
    out, landing, was = [], None, {"done": False, "eof": False}
    for _ in range(steps):
        tel = rig.step()
        done, eof = tel.nodes["look.sbg_done"] > 0.5, tel.nodes["look.eof"] > 0.5
        head = np.array(tel.peaks["head_q"])
        if done and not was["done"]:
            landing = gaze_error_deg(kin, head, BALL.centre)
        if eof and not was["eof"] and landing is not None:
            out.append((landing, gaze_error_deg(kin, head, BALL.centre)))
            landing = None
        was.update(done=done, eof=eof)
    return out


@pytest.fixture(scope="module")
def reach_fixations():
    return _fixations("reach")


def test_in_reaching_the_gaze_is_pulled_onto_the_target_before_the_fixation_ends(reach_fixations):
    assert reach_fixations, "no saccade ended"
    landing, end = reach_fixations[0]
    assert landing > 1.0, reach_fixations  # the crippled gain lands short: there is something to correct
    assert end < 0.3 * landing, reach_fixations
    assert end < 0.6, reach_fixations


@pytest.mark.parametrize("mode, centring_rate", [("reach", 0.0), ("look", None)], ids=["no-correction", "look"])
def test_without_the_correction_and_in_free_looking_the_landing_error_stays(mode, centring_rate):
    fixations = _fixations(mode, centring_rate)
    assert fixations, "no saccade ended"
    landing, end = fixations[0]
    assert landing > 1.0 and end > 0.8 * landing, fixations
