"""The colour choice of a sequence (brain.reaching.sequencing, ``seq.colour``): balls close together, and balls of
neighbouring hues, are each chosen once in a round.

5 cm balls 8 cm apart touch in the camera image. Without a colour choice the target field saw one blob and its peak
formed between two balls; the saccade landed between and one ball was never reached (an 8 cm square on these tests'
maps, a round of four reaches: red twice, blue never). The choice picks one hue first, so that the target field sees
one ball. Its input is weighted by each cell's share of a hue bin: five balls of warm hues (24-26 deg apart) put
orange's smaller share in yellow's bin, and unweighted, once orange was reached, its detection there was chosen again
and again (a round of five: orange four times; yellow, green and cyan never).
"""

from __future__ import annotations

import numpy as np
import pytest

from body.scene import NAMED_COLOURS, SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import RetinaParams, hue_bin, hue_of_rgb
from experiments.reach import SequenceConfig, run_sequence
from experiments.rig import InProcessRig

HUE_BINS = RetinaParams().hue_bins
STAND = 0.129  # the ball's centre at the hand's gaze height (experiments.reach.stand_to for a 5 cm ball)


def _balls(*specs) -> list[SceneObject]:
    return [SceneObject(name, colour, "sphere", 0.05, pos, stand=STAND) for name, colour, pos in specs]


SQUARE = _balls(
    ("r", "red", (0.60, -0.04)),
    ("y", "yellow", (0.68, -0.04)),
    ("g", "green", (0.60, 0.04)),
    ("b", "blue", (0.68, 0.04)),
)
WARM = _balls(
    ("red", "red", (0.5, 0.1)),
    ("orange", "orange", (0.7, 0.1)),
    ("yellow", "yellow", (0.6, 0.0)),
    ("green", "green", (0.5, -0.1)),
    ("cyan", "cyan", (0.7, -0.1)),
)


def test_the_square_s_balls_nearly_touch_and_two_warm_hues_share_a_bin():
    pos = np.array([b.position for b in SQUARE])
    gaps = [np.hypot(*(p - q)) - 0.05 for i, p in enumerate(pos) for q in pos[i + 1 :]]
    assert min(gaps) <= 0.03, gaps
    orange, yellow = (hue_bin(hue_of_rgb(NAMED_COLOURS[c]), HUE_BINS) for c in ("orange", "yellow"))
    assert int(orange) + 1 == int(yellow)  # orange's upper bin is yellow's lower one


def _run(path, balls):
    brain = Brain(BrainConfig(seed=5))
    brain.load_maps(path)
    rig = InProcessRig(brain)
    choices, step, was = [], rig.step, {"trigger": False}

    def recording_step():
        tel = step()
        trigger = tel.nodes["look.trigger"] > 0.5
        if trigger and not was["trigger"]:  # a saccade starts: what the colour choice holds
            choices.append(np.flatnonzero(brain.sim.output("seq.colour") > 0.5))
        was["trigger"] = trigger
        return tel

    rig.step = recording_step
    n = len(balls)  # one round: every ball once (a round's end and the next are tests/reaching/test_sequencing.py's)
    return run_sequence(rig, balls, SequenceConfig(reaches=n, max_steps=n * 1500)), choices


@pytest.mark.timeout(600)
@pytest.mark.parametrize("balls", [SQUARE, WARM], ids=["square_8cm", "warm_hues"])
def test_a_sequence_reaches_each_ball_once_in_a_round(learned_reach, balls):
    _, path, _ = learned_reach
    report, choices = _run(path, balls)
    s = report["summary"]
    assert s["stopped"] is None, s
    assert all(n == 1 for n in s["per_object"].values()), s["per_object"]
    assert s["max_error_m"] < 0.05, s
    # Before every saccade one colour was chosen: one bin, or two neighbours (a hue between two bins).
    assert choices, "no saccade recorded"
    for bins in choices:
        assert 1 <= bins.size <= 2, choices
        assert bins.size == 1 or min(bins[1] - bins[0], HUE_BINS - (bins[1] - bins[0])) == 1, choices
