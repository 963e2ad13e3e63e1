"""Objects in a line away from the robot: each choice of a sequence stores one colour, and every object is chosen.

From the survey gaze the two far balls of such a line (x = 0.68 and 0.80 m) are 4-5 retina cells apart. With the
target field's global inhibition alone, once the nearer two were reached, the field kept a peak on each of the far
ones, the saccade went between them and the sequence's store read both colours: one reach counted for two objects,
and the round's next choice went back to the nearest ball (in process on a demo's maps: 3 / 2 / 2 / 1 reaches in 8,
the farthest once). ``LookingParams.target_surround`` makes neighbouring percepts compete (tests/brain/
test_target_selection.py for the field alone). What is checked here is the choice, the store, not where the hand
ended: the session's maps were learned on goals up to x = 0.7 m only.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from body.scene import SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import hue_bin, hue_of_rgb
from experiments.reach import SequenceConfig, run_sequence, stand_to
from experiments.rig import InProcessRig


def _ball(name: str, rgb: tuple[int, int, int], x: float) -> SceneObject:
    """A 5 cm ball at (x, 0) on the stand that puts it at the hand's gaze height, as sequences place them."""
    ball = SceneObject(name, rgb, "sphere", 0.05, (x, 0.0))
    return dataclasses.replace(ball, stand=stand_to(ball))


LINE = [
    _ball("red", (220, 30, 30), 0.42),
    _ball("orange", (240, 130, 20), 0.55),
    _ball("green", (30, 170, 50), 0.68),
    _ball("blue", (30, 60, 220), 0.80),
]


def _colours(memory: np.ndarray) -> set[str]:
    """The balls whose hue the sequence memory holds: each held bin counts for the ball of the nearest hue."""
    bins = memory.size
    hues = {ball.name: hue_bin(hue_of_rgb(ball.colour), bins) for ball in LINE}

    def nearest(i: int) -> str:
        return min(hues, key=lambda n: min(abs(i - hues[n]) % bins, bins - abs(i - hues[n]) % bins))

    return {nearest(int(i)) for i in np.flatnonzero(memory > 0.5)}


@pytest.mark.timeout(600)
def test_each_choice_along_a_depth_line_stores_one_colour_and_every_ball_is_chosen(learned_reach):
    _, path, _ = learned_reach
    brain = Brain(BrainConfig(seed=1))
    brain.load_maps(path)
    rig = InProcessRig(brain)
    stores: list[set[str]] = []  # colours the memory gained in each store
    step, was = rig.step, {"store": False, "before": set()}

    def recording_step():
        tel = step()
        store = tel.nodes["seq.store"] > 0.5
        held = _colours(brain.sim.output("seq.reached"))
        if store and not was["store"]:
            was["before"] = held
        if was["store"] and not store:  # the store is over: what did it add?
            stores.append(held - was["before"])
        was["store"] = store
        return tel

    rig.step = recording_step
    report = run_sequence(rig, LINE, SequenceConfig(reaches=8, max_steps=8 * 1500))
    assert report["summary"]["stopped"] is None, report["summary"]
    assert len(stores) >= 8
    assert all(len(added) == 1 for added in stores), stores
    # two rounds: every ball chosen twice
    chosen = [next(iter(added)) for added in stores[:8]]
    assert all(chosen.count(b.name) == 2 for b in LINE), chosen
