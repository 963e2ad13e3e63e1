"""The target field selects one of two equal objects a few cells apart, and the target memory holds that one, not
the place between them (two balls 10-12 cm apart far out on the table, 4-5 retina cells apart from the survey gaze).

The sequence where that failed without the field's inhibitory surround: tests/reaching/test_depth_line.py (here,
with nothing reached before, the field selected one even without it). Both balls are green: a cue-less reach is a
sequence, whose colour choice (``seq.colour``) would take a ball of another colour out of the percept first; two of
one colour leave the choice between them to the target field.
"""

from __future__ import annotations

import dataclasses

import cv2
import numpy as np
import pytest

from body import SceneObject
from body.scene import NAMED_COLOURS
from brain.controller import Brain, BrainConfig
from brain.looking import LookingParams
from brain.perception import hue_bin, hue_of_rgb
from experiments.reach import stand_to
from experiments.rig import InProcessRig


def _peaks(out: np.ndarray) -> list[tuple[float, float]]:
    """Centroids (x, y) of the connected regions where ``out`` > 0.5."""
    n, labels = cv2.connectedComponents((out > 0.5).astype(np.uint8), connectivity=8)
    return [tuple(np.argwhere(labels == i).mean(axis=0)) for i in range(1, n)]


def _balls(sim, bins: int) -> list[tuple[float, float]]:
    """The percepts of the two balls (the perceptual field's output in their hue bins; the hand is also in view)."""
    hues = [hue_bin(hue_of_rgb(NAMED_COLOURS[c]), bins) for c in ("green",)]
    keep = sorted({int(h) % bins for h in hues} | {int(h + 1) % bins for h in hues})
    return _peaks(sim.output("perceptual")[..., keep].max(axis=2))


def _first_choice(looking: LookingParams, far: tuple[float, float]):
    """Two green balls on stands at x = far[0] and far[1] m (y = 0), seen from the initial gaze (the survey
    gaze of a sequence), perceived before a cue-less reach begins; the peaks of the percept (over hue), the target
    field and the target memory when the memory first holds a peak."""
    rig = InProcessRig(Brain(BrainConfig(looking=looking)))
    for name, colour, x in (("g1", "green", far[0]), ("g2", "green", far[1])):
        ball = SceneObject(name=name, colour=colour, shape="sphere", size=0.05, position=(x, 0.0))
        rig.add(dataclasses.replace(ball, stand=stand_to(ball)))
    sim = rig.brain.sim
    rig.set_mode("idle")  # the percepts form first: the target field then gets both at once (as after a reach)
    for _ in range(50):
        rig.step()
    bins = looking.retina.shape[2]
    assert len(_balls(sim, bins)) == 2
    rig.set_mode("reach")
    for _ in range(300):
        rig.step()
        memory = _peaks(sim.output("target_memory"))
        if memory:
            percepts = _balls(sim, bins)
            return percepts, _peaks(sim.output("target")), memory
    raise AssertionError("the target memory never formed a peak")


@pytest.mark.parametrize("far", [(0.68, 0.80), (0.66, 0.76)])
def test_one_of_two_equal_neighbours_is_selected_and_held(far):
    percepts, target, memory = _first_choice(LookingParams(), far)
    assert len(percepts) == 2 and np.hypot(*np.subtract(*percepts)) < 6.0, percepts  # neighbours in the image
    assert len(target) == 1 and len(memory) == 1, (target, memory)
    # the memory holds one of the two balls, not the place between them
    assert min(np.hypot(*np.subtract(memory[0], p)) for p in percepts) < 1.0, (memory, percepts)
