"""The adaptive saccade gain map of the looking system (paper Fig. 2; the paper's refs [9]-[11]).

For each motor component k (pan, tilt), G_k(r, m) is a gain over coarse retinal target position r and head position m
before the saccade. It is read out where the target DNF and the motor-memory DNF have their peaks,

    G_k = sum W_k(r, m) a(r) b(m) / sum a(r) b(m),     a = pooled f(target), b = pooled f(motor memory),

and adapted after each saccade by the post-saccadic error, in that same region:

    tau_a dW_k/dt = c_adapt(t) * eps_k(t) * g0 * a(r) b(m) / max(a b)

with eps_k the relative post-saccadic error of component k (positive when the saccade fell short) and g0 the naive
gain, so a full adaptation window moves the gain by about eps_k * g0 * T / tau_a.
"""

from __future__ import annotations

import numpy as np


class AdaptiveGainMap:
    """W[k, rx, ry, mp, mt]; ``naive`` (g0 per component) must be set (:meth:`set_naive`) before it is used."""

    def __init__(self, retina_cells: tuple[int, int], gaze_cells: tuple[int, int], tau: float):
        self.W = np.zeros((2, *retina_cells, *gaze_cells))
        self.naive: tuple[float, float] | None = None
        self.tau = tau
        self._P = np.empty((*retina_cells, *gaze_cells))

    def set_naive(self, naive: tuple[float, float], fill: bool) -> None:
        """Set the step scale g0 and, with ``fill``, reset the whole map to it (a naive, untrained map)."""
        self.naive = naive
        if fill:
            self.W[0].fill(naive[0])
            self.W[1].fill(naive[1])

    def _region(self, a: np.ndarray, b: np.ndarray) -> float:
        np.multiply.outer(a, b, out=self._P)
        return float(self._P.sum())

    def readout(self, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        """(G_pan, G_tilt) at the region a (x) b, or None when either field has no peak."""
        total = self._region(a, b)
        if total <= 1e-9:
            return None
        return np.tensordot(self.W, self._P, axes=4) / total

    def adapt(self, dt: float, c_adapt: float, eps: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
        """One Euler step of the adaptation equation (nothing when the gate is closed or a field has no peak)."""
        if c_adapt <= 0.0 or self.naive is None or not np.all(np.isfinite(eps)):
            return
        if self._region(a, b) <= 1e-9:
            return
        P = self._P / self._P.max()
        for k in range(2):
            self.W[k] += (dt / self.tau) * c_adapt * eps[k] * self.naive[k] * P
