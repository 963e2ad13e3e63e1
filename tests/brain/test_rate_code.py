"""Space-to-rate read-outs (brain.rate_code) and the sigmoids' inverses they use."""

from __future__ import annotations

import numpy as np
import pytest

from brain.dnf.sigmoids import AbsSigmoid, Logistic, sigmoid_value
from brain.rate_code import activation_centroid, centroid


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
