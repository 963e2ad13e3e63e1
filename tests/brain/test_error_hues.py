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
    rig.set_mode("reach", hue_of_rgb(RED.colour))
    bins = brain.config.looking.retina.hue_bins
    red_bin = round(hue_bin(hue_of_rgb(RED.colour), bins)) % bins
    green_bin = round(hue_bin(hue_of_rgb(GREEN.colour), bins)) % bins
    during, after = [], []
    was_done = False
    for _ in range(400):
        tel = rig.step()
        done = tel.nodes["look.sbg_done"] > 0.5
        weights = brain.looking.hue_weights
        pattern = brain.sim.output("error_hues")
        if done:
            during.append((None if weights is None else weights.copy(), pattern[:, :, green_bin].max()))
        elif was_done:
            after.append((weights, pattern.min()))
        was_done = done
    assert during, "no saccade ended"
    weights, green_in_pattern = during[0]
    assert weights is not None and weights[red_bin] == 1.0, weights
    assert weights[green_bin] == 0.0 and green_in_pattern == 0.0, "the neighbour's colour must not count"
    assert after and after[0][0] is None and after[0][1] == 1.0, "after the fixation every hue counts again"
