"""The three regimes of a DNF (detection, selection, working memory) arise from Eq. (1) with the right parameters."""

import numpy as np
import pytest

from tests.brain.regimes import DETECTION, MEMORY, SELECTION, count_peaks, field_with_inputs


def test_detection_peak_forms_above_threshold_and_decays_after_removal():
    sim = field_with_inputs(DETECTION, [(6.0, (20.0, 30.0))])
    sim.run(300)
    u = sim.activation("u")
    assert count_peaks(u) == 1
    assert np.unravel_index(np.argmax(u), u.shape) == (20, 30)
    sim.set_gauss("s0", amplitude=0.0)
    sim.run(300)
    assert sim.activation("u").max() < -4.0  # back near the resting level h = -5: no memory in this regime


def test_detection_no_peak_for_subthreshold_input():
    sim = field_with_inputs(DETECTION, [(3.0, (20.0, 30.0))])
    sim.run(300)
    assert count_peaks(sim.activation("u")) == 0


@pytest.mark.parametrize("seed", range(4))
def test_selection_two_comparable_inputs_give_exactly_one_peak(seed):
    sim = field_with_inputs(SELECTION, [(6.0, (15.0, 25.0)), (6.0, (35.0, 25.0))], seed=seed)
    sim.run(400)
    u = sim.activation("u")
    assert count_peaks(u) == 1
    at_a, at_b = u[15, 25], u[35, 25]
    assert (at_a > 0) != (at_b > 0), (at_a, at_b)


def test_selection_winner_depends_on_the_noise_seed():
    winners = set()
    for seed in range(8):
        sim = field_with_inputs(SELECTION, [(6.0, (15.0, 25.0)), (6.0, (35.0, 25.0))], seed=seed)
        sim.run(400)
        u = sim.activation("u")
        winners.add(bool(u[15, 25] > u[35, 25]))
    assert winners == {True, False}


def test_working_memory_peak_sustains_after_input_removed():
    sim = field_with_inputs(MEMORY, [(6.0, (22.0, 18.0))])
    sim.run(300)
    sim.set_gauss("s0", amplitude=0.0)
    sim.run(500)  # 5 s = 50 time constants without input
    u = sim.activation("u")
    assert count_peaks(u) == 1
    assert np.unravel_index(np.argmax(u), u.shape) == (22, 18)
