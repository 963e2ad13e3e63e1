"""Space-to-rate read-outs (brain.rate_code), the axes they map onto, and the sigmoids' inverses they use."""

from __future__ import annotations

import numpy as np
import pytest

from brain.dnf.sigmoids import AbsSigmoid, Logistic, sigmoid_value
from brain.rate_code import Axis, activation_centroid, centroid


@pytest.mark.parametrize("sigmoid", [Logistic(1.5), Logistic(4.0, threshold=-1.0), AbsSigmoid(4.0, threshold=0.2)])
def test_a_sigmoids_inverse_gives_back_the_level(sigmoid):
    levels = np.array([0.01, 0.3, 0.5, 0.9, 0.99])
    u = np.array([sigmoid.inverse(y) for y in levels])
    assert np.all(np.diff(u) > 0)  # monotonic, as f is
    assert np.allclose(sigmoid_value(sigmoid, u), levels, rtol=0, atol=1e-12)
    assert sigmoid.inverse(0.5) == pytest.approx(sigmoid.threshold)
    for bad in (0.0, 1.0, -0.2, 1.5):
        with pytest.raises(ValueError, match="level"):
            sigmoid.inverse(bad)


NODE = 12.0


def _readout(cells: int = 40) -> np.ndarray:
    """The activation a map's read-out gives a field at a learned node next to the workspace's edge: the node's
    hand blob (cell 12) and weaker blobs of the neighbours on one side (cells 17, 22), far above threshold."""
    x = np.arange(cells)
    blobs = [(30.0, NODE), (10.0, NODE + 5), (6.0, NODE + 10)]
    return -5.0 + sum(a * np.exp(-0.5 * ((x - c) / 2.5) ** 2) for a, c in blobs)


def test_the_activation_centroid_is_pulled_less_where_the_output_saturates():
    sigmoid = Logistic(1.5)
    u = _readout()
    out = sigmoid_value(sigmoid, u)
    assert (out > 0.99).sum() >= 5  # a saturated plateau
    plateau, _ = centroid(out, threshold=0.3)  # its middle, whatever the input's shape inside it
    (pos,), mass = activation_centroid(u, sigmoid, 0.3)
    assert mass > 0
    assert NODE < pos < plateau[0]  # both are pulled towards the neighbours ...
    assert pos - NODE < 0.6 * (plateau[0] - NODE)  # ... the activation's centroid much less
    assert plateau[0] - pos > 1.5
    # the same region is read as the output's: nothing outside the level counts, however low it is there
    lower = u.copy()
    lower[out <= 0.3] -= 100.0
    assert activation_centroid(lower, sigmoid, 0.3)[0][0] == pytest.approx(pos)


def test_the_activation_centroid_is_undefined_below_the_level():
    sigmoid = Logistic(1.5)
    pos, mass = activation_centroid(np.full((6, 5), -3.0), sigmoid, 0.3)
    assert mass == 0.0 and np.isnan(pos).all() and pos.shape == (2,)


def test_a_brain_refuses_a_hand_target_level_its_sigmoid_never_reaches():
    from brain.controller import Brain, BrainConfig
    from brain.reaching import ReachingParams

    with pytest.raises(ValueError, match="target_readout_level"):
        Brain(BrainConfig(reaching=ReachingParams(target_readout_level=1.0)))


@pytest.mark.parametrize("scale", ["linear", "log"])
def test_an_axis_maps_values_to_cells_and_back(scale):
    axis = Axis(0.45, 1.05, 48, scale)
    values = np.linspace(0.3, 1.2, 37)  # beyond both ends too
    back = [axis.to_value(axis.to_cell(v)) for v in values]
    assert np.allclose(back, values, rtol=0, atol=1e-12)
    # the range's ends are the outer edges of the first and the last cell
    assert axis.to_cell(0.45) == pytest.approx(-0.5) and axis.to_cell(1.05) == pytest.approx(47.5)


def test_a_log_axis_gives_small_values_finer_cells():
    lin, log = Axis(0.45, 1.05, 48), Axis(0.45, 1.05, 48, "log")
    edges = np.array([log.to_value(c - 0.5) for c in range(49)])
    widths = np.diff(edges)
    centres = (edges[:-1] + edges[1:]) / 2
    assert np.allclose(widths / centres, widths[0] / centres[0], rtol=1e-3)  # each cell a fixed fraction of its value
    assert widths[0] < lin.step < widths[-1]
    # a step of 0.02 near the low end spans more cells than the same step near the high end
    assert log.to_cell(0.62) - log.to_cell(0.60) > 1.4 * (log.to_cell(0.92) - log.to_cell(0.90))
    # a value the axis cannot represent lands far below it, as a finite cell (a Gaussian input there is nothing)
    for v in (0.0, -0.3):
        assert np.isfinite(log.to_cell(v)) and log.to_cell(v) < -100


@pytest.mark.parametrize(
    "args, message",
    [
        ((0.0, 1.0, 10, "log"), "low > 0"),
        ((1.0, 0.5, 10), "low < high"),
        ((0.0, float("nan"), 10), "low < high"),
        ((0.0, 1.0, 0), "cells"),
        ((0.0, 1.0, 2.5), "cells"),
        ((0.0, 1.0, 10, "cubic"), "scale"),
    ],
)
def test_an_axis_that_cannot_map_is_refused(args, message):
    with pytest.raises(ValueError, match=message):
        Axis(*args)


def test_maps_files_record_the_axis_scale():
    assert Axis(-0.8, 0.8, 48).meta() == [-0.8, 0.8, 48]
    assert Axis(0.45, 1.05, 48, "log").meta() == [0.45, 1.05, 48, "log"]
