"""Objects whose hues lie midway between the perceptual field's hue bins: a sequence reaches every one of them.

Such an object is detected in one or in both of its two bins, depending on its shading. The target field took the
perceptual output summed over hue, so an object detected in two bins counted twice: with four such balls from the
survey gaze it kept a peak on each of the two that did, every saccade went between them, and the sequence made no
reach at all (in process on a demo's maps). It now takes the maximum over hue, and selects with a global inhibition
that its logistic output (no resting tails) lets be strong (``LookingParams.target_beta``, ``target_inhibition``).
"""

from __future__ import annotations

import colorsys
import dataclasses

import pytest

from body.scene import SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import RetinaParams, hue_bin, hue_of_rgb
from experiments.reach import SequenceConfig, run_sequence, stand_to
from experiments.rig import InProcessRig

HUE_BINS = RetinaParams().hue_bins


def _ball(hue_deg: float, x: float, y: float) -> SceneObject:
    r, g, b = colorsys.hsv_to_rgb(hue_deg / 360.0, 0.85, 0.9)
    rgb = tuple(int(round(255 * c)) for c in (r, g, b))
    ball = SceneObject(f"h{hue_deg:g}", rgb, "sphere", 0.05, (x, y))
    return dataclasses.replace(ball, stand=stand_to(ball))


BALLS = [
    _ball(258.0, 0.50, -0.15),
    _ball(348.0, 0.70, 0.15),
    _ball(78.75, 0.55, 0.12),
    _ball(168.75, 0.72, -0.12),
]


def test_the_balls_lie_between_hue_bins():
    for ball in BALLS:
        frac = hue_bin(hue_of_rgb(ball.colour), HUE_BINS) % 1.0
        assert 0.4 < frac < 0.6, (ball.name, frac)


@pytest.mark.timeout(600)
def test_a_sequence_reaches_each_of_four_balls_between_hue_bins_twice(learned_reach):
    _, path, _ = learned_reach
    brain = Brain(BrainConfig(seed=1))
    brain.load_maps(path)
    report = run_sequence(InProcessRig(brain), BALLS, SequenceConfig(reaches=8, max_steps=8 * 1500))
    s = report["summary"]
    assert s["stopped"] is None, s
    assert all(n == 2 for n in s["per_object"].values()), s["per_object"]
