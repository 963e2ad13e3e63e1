"""The reaching gaze field's population code (brain.reaching.architecture.ReachingParams): the default even code (a
log-scaled tilt axis, a pan width that grows with the tilt) and the uniform one, as the gaze input the field actually
receives."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from brain.controller import Brain, BrainConfig
from brain.rate_code import Axis
from brain.reaching import ReachingParams

UNIFORM = dataclasses.replace(
    ReachingParams(), gaze_tilt=Axis(0.45, 1.05, 48), gaze_sigma=(2.5, 4.5), gaze_pan_sigma_exponent=0.0
)


def _widths(brain: Brain, tilt: float) -> tuple[float, float]:
    """Widths [cells] of the gaze input along pan and tilt with the head at (0, tilt): for a sampled Gaussian,
    ln g(i + 1) - 2 ln g(i) + ln g(i - 1) = -1 / sigma^2 at every cell i, wherever the field's edge cuts it."""
    brain.reaching.before_step(np.array([0.0, tilt]), np.array([0.6, 0.0, 0.15]))
    g = np.log(brain.sim.output("reach.gaze_input"))
    i, j = np.unravel_index(np.argmax(g), g.shape)
    pan = g[i - 1 : i + 2, j]
    tlt = g[i, j - 1 : j + 2]
    return tuple(float(1.0 / np.sqrt(-(v[0] - 2 * v[1] + v[2]))) for v in (pan, tlt))


def test_the_gaze_input_is_wider_in_pan_where_the_gaze_looks_further_down():
    p = ReachingParams()
    brain = Brain(BrainConfig())
    (pan_far, tilt_far), (pan_near, tilt_near) = _widths(brain, 0.61), _widths(brain, 0.89)
    assert pan_near / pan_far == pytest.approx((0.89 / 0.61) ** p.gaze_pan_sigma_exponent, rel=0.02)
    assert pan_far < p.gaze_sigma[0] < pan_near  # the declared width holds at the middle tilt
    assert tilt_far == pytest.approx(p.gaze_sigma[1], rel=0.02) and tilt_near == pytest.approx(tilt_far, rel=0.02)
    # beyond the field's tilt range the width stops growing
    assert brain.reaching.gaze_sigma(1.3) == brain.reaching.gaze_sigma(p.gaze_tilt.high)
    assert brain.reaching.gaze_sigma(-0.2) == brain.reaching.gaze_sigma(p.gaze_tilt.low)


def test_with_the_uniform_code_the_pan_width_is_one_everywhere():
    flat = UNIFORM
    brain = Brain(BrainConfig(reaching=flat))
    assert _widths(brain, 0.61)[0] == pytest.approx(_widths(brain, 0.89)[0], rel=1e-6)
    assert _widths(brain, 0.61)[0] == pytest.approx(flat.gaze_sigma[0], rel=0.02)


def test_the_tilt_cells_are_a_fixed_fraction_of_the_tilt():
    axis = ReachingParams().gaze_tilt
    # a tenth of a radian at the far edge of the workspace spans more cells than one near the robot ...
    assert axis.to_cell(0.70) - axis.to_cell(0.60) > 1.3 * (axis.to_cell(0.90) - axis.to_cell(0.80))
    # ... and equal ratios of tilt span equal numbers of cells
    assert axis.to_cell(0.70) - axis.to_cell(0.60) == pytest.approx(axis.to_cell(0.80 * 7 / 6) - axis.to_cell(0.80))
