"""After a saccade the error field looks for the saccade target's colour (LookingParams.error_hue_floor): the hue
profile of the percept inside the target memory's peak, taken at the trigger, weights the error field's input and
its read-out until the fixation ends; then every hue counts again."""

from __future__ import annotations

from body.scene import SceneObject
from brain.controller import Brain, BrainConfig
from brain.perception import hue_bin, hue_of_rgb
from experiments.rig import InProcessRig

RED = SceneObject("red", (230, 40, 40), "sphere", 0.05, (0.6, 0.12), stand=0.129)
GREEN = SceneObject("green", (40, 220, 60), "sphere", 0.05, (0.6, 0.04), stand=0.129)  # ~5 cells beside it


def test_the_error_field_takes_the_target_colour_for_one_fixation():
    brain = Brain(BrainConfig(seed=2))
    rig = InProcessRig(brain)
    rig.add(RED)
    rig.add(GREEN)
    rig.set_mode("reach")  # no cue: the brain chooses one of the two, both are percepts
    bins = brain.config.looking.retina.hue_bins
    colour_bin = {b.name: round(hue_bin(hue_of_rgb(b.colour), bins)) % bins for b in (RED, GREEN)}
    during, after = [], []
    was_done = False
    for _ in range(400):
        tel = rig.step()
        done = tel.nodes["look.sbg_done"] > 0.5
        weights = brain.looking.hue_weights
        perceptual = brain.sim.output("perceptual")
        to_error = brain.sim.output("error_percept")
        # Per ball: the most the error field gets where that ball is seen (its hue bin active), None if unseen.
        seen = {}
        for name, b in colour_bin.items():
            cells = perceptual[:, :, b] > 0.5
            seen[name] = float(to_error[cells].max()) if cells.any() else None
        if done:
            during.append((None if weights is None else weights.copy(), seen))
        elif was_done:
            after.append((weights, seen))
        was_done = done
    assert during and after, "no fixation ended"
    weights, seen = during[-1]
    assert weights is not None, "a saccade's target colour was not taken"
    target = [n for n, b in colour_bin.items() if weights[b] == 1.0]
    other = [n for n, b in colour_bin.items() if weights[b] == 0.0]
    assert len(target) == 1 and len(other) == 1, weights
    assert None not in seen.values(), f"both balls should be in view after the saccade: {seen}"
    assert seen[target[0]] > 0.5 and seen[other[0]] < 0.05, f"the neighbour's colour must not count: {seen}"
    weights, seen = after[0]
    assert weights is None and seen[other[0]] is not None and seen[other[0]] > 0.5, "after it every hue counts"
