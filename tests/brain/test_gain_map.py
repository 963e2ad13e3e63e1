"""The adaptive gain map's rule (brain.gain_map) on a synthetic head: one region, saccades to random offsets.

The synthetic head needs the amplitude u*(r) = A r + c (0, x^2) for a target at retinal offset r = (x, y) cells: a
linear part with a pan-tilt coupling, and the curvature of a pan seen by a camera that looks down. A saccade with the
gains M lands with the retinal error e = A^-1 (u* - M z(r)), which is what the looking system measures.
"""

import numpy as np
import pytest

from brain.gain_map import AdaptiveGainMap

A = np.array([[-0.020, 0.002], [0.003, 0.015]])  # rad per cell
NAIVE = (-0.010, 0.008)
CELLS = ((4, 3), (3, 2))


def _needed(r: np.ndarray, curvature: float) -> np.ndarray:
    return A @ r + np.array([0.0, curvature * r[0] ** 2])


def _region():
    a = np.zeros(CELLS[0])
    b = np.zeros(CELLS[1])
    a[1, 2] = b[2, 0] = 1.0
    return a, b


def _train(gmap: AdaptiveGainMap, curvature: float, n: int, seed: int) -> None:
    rng = np.random.default_rng(seed)
    a, b = _region()
    for _ in range(n):
        r = rng.uniform(-20, 20, 2)
        M = gmap.readout(a, b)
        e = np.linalg.solve(A, _needed(r, curvature) - gmap.amplitude(M, r))
        M_star = gmap.target_matrix(M, r, e, r0=2.0)
        for _ in range(10):  # an adaptation window of 10 steps of tau / 5: most of the way to M*
            gmap.adapt(dt=0.2 * gmap.tau, c_adapt=1.0, M_star=M_star, a=a, b=b)


def _residual_deg(gmap: AdaptiveGainMap, curvature: float, seed: int) -> float:
    """Median angle [deg] between the needed and the given amplitude over fresh offsets."""
    rng = np.random.default_rng(seed + 1000)
    M = gmap.readout(*_region())
    out = [
        np.degrees(np.linalg.norm(_needed(r, curvature) - gmap.amplitude(M, r))) for r in rng.uniform(-20, 20, (200, 2))
    ]
    return float(np.median(out))


def _fresh(quadratic: float | None) -> AdaptiveGainMap:
    gmap = AdaptiveGainMap(*CELLS, tau=0.15, spread=(1.0, 0.5), quadratic=quadratic)
    gmap.set_naive(NAIVE, fill=True)
    return gmap


@pytest.mark.parametrize("quadratic", [None, 16.0])
def test_the_map_learns_a_linear_head_from_naive_gains(quadratic):
    gmap = _fresh(quadratic)
    before = _residual_deg(gmap, 0.0, 0)
    _train(gmap, 0.0, 80, seed=0)
    after = _residual_deg(gmap, 0.0, 0)
    assert before > 5.0  # naive: about half the gain (the median offset is ~15 cells)
    assert after < 0.02 * before


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_quadratic_terms_learn_the_curvature_a_linear_map_cannot(seed):
    curvature = -0.0001  # rad per cell^2: 2.3 deg of tilt at x = 20 cells
    linear, quadratic = _fresh(None), _fresh(16.0)
    _train(linear, curvature, 150, seed)
    _train(quadratic, curvature, 150, seed)
    lin, quad = _residual_deg(linear, curvature, seed), _residual_deg(quadratic, curvature, seed)
    assert lin > 0.3  # the linear map leaves part of the curvature, whatever it is taught
    assert quad < 0.2 * lin
    a, b = _region()
    assert quadratic.readout(a, b)[1, 2] < 0  # tilt from x^2 / s took the head's sign


def test_an_error_larger_than_the_saccade_teaches_nothing():
    gmap = _fresh(16.0)
    M = gmap.readout(*_region())
    r = np.array([3.0, 1.0])
    assert np.array_equal(gmap.target_matrix(M, r, np.array([5.0, 0.0]), r0=2.0), M)
    assert not np.array_equal(gmap.target_matrix(M, r, np.array([1.0, 0.0]), r0=2.0), M)


def test_adaptation_stays_in_its_region_and_needs_the_gate():
    gmap = _fresh(16.0)
    a, b = _region()
    M_star = gmap.readout(a, b) * 1.5
    W0 = gmap.W.copy()
    gmap.adapt(0.01, 0.0, M_star, a, b)  # gate closed
    gmap.adapt(0.01, 1.0, M_star, np.zeros_like(a), b)  # no target peak
    assert np.array_equal(gmap.W, W0)
    gmap.adapt(0.01, 1.0, M_star, a, b)
    moved = np.abs(gmap.W - W0).max(axis=(0, 1))
    assert moved[1, 2, 2, 0] == moved.max() > 0
    assert moved[3, 0, 0, 1] < 1e-3 * moved.max()  # far from the region the smoothing has almost no weight


def test_the_map_has_the_terms_its_scale_asks_for():
    assert _fresh(None).W.shape == (2, 2, *CELLS[0], *CELLS[1])
    assert _fresh(16.0).W.shape == (2, 5, *CELLS[0], *CELLS[1])
    assert np.allclose(_fresh(16.0).terms_of(np.array([4.0, -2.0])), [4.0, -2.0, 1.0, -0.5, 0.25])
    with pytest.raises(ValueError, match="scale"):
        AdaptiveGainMap(*CELLS, tau=0.15, quadratic=0.0)
