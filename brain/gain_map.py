"""The adaptive saccade gain map of the looking system (paper Fig. 2; the paper's refs [9]-[11]).

The map holds, for each coarse retinal target position r and head position m before the saccade, a 2 x F gain
matrix M(r, m) from terms of the target's retinal offset (x, y cells from the image centre) to the saccade's
amplitude (pan, tilt):

    amplitude = M z,    z = (x, y, x^2 / s, x y / s, y^2 / s)   (F = 5; z = (x, y) and F = 2 without ``quadratic``)

The first two columns are the linear gains: a matrix, not two numbers, because a pan-tilt head couples the axes. The
quadratic columns are there because the coupling is not linear: panning while the camera looks down moves the image
of a target along a curve, so a purely horizontal offset needs a tilt that grows with x^2 (measured on the linear
map: the post-saccadic vertical error was -0.004 x^2 cells, correlation -0.7 to -0.9 with x^2, a bias of -0.7 cells
on average that no linear gain can remove). The map is read out where the target DNF and the motor-memory DNF have
their peaks,

    M = sum W(r, m) a(r) b(m) / sum a(r) b(m),     a = pooled f(target memory), b = pooled f(motor memory),

and the burst generator's output is scaled by M z. After each saccade it adapts, in that region (widened by
smoothing), towards the matrix the saccade should have had:

    tau_a dW/dt = c_adapt(t) * (M* - W) * s(r, m),    s = (a (x) b) smoothed, divided by its maximum,
    M* = M + L e z^T / (|z|^2 + r0^2),     L = the linear gains (the first two columns of M)

with e the post-saccadic retinal error: the residual, translated into motor space by the linear gains (as a
corrective saccade would be), is added along z (the smallest change of M that would have brought the target to the
centre: a normalised least-mean-squares step). r0 keeps nearly-aligned targets from making large changes; errors
larger than the saccade are ignored.
"""

from __future__ import annotations

import numpy as np


class AdaptiveGainMap:
    """W[k, j, rx, ry, gp, gt] (motor component k, term j of z); call :meth:`set_naive` before use.

    ``quadratic``: the scale s [cells] of the quadratic terms, or None for the linear map (z = r)."""

    def __init__(
        self,
        retina_cells: tuple[int, int],
        gaze_cells: tuple[int, int],
        tau: float,
        spread: tuple[float, float] = (2.0, 1.0),
        quadratic: float | None = 16.0,
    ):
        if quadratic is not None and not quadratic > 0:
            raise ValueError(f"the quadratic terms' scale must be > 0 cells or None, got {quadratic!r}")
        self.quadratic = quadratic
        self.terms = 2 if quadratic is None else 5
        self.W = np.zeros((2, self.terms, *retina_cells, *gaze_cells))
        self.naive: tuple[float, float] | None = None
        self.tau = tau
        self._P = np.empty((*retina_cells, *gaze_cells))
        # Gaussian smoothing matrices along the retina dimensions (spread[0]) and the gaze dimensions (spread[1]).
        self._smooth = [self._gauss_matrix(n, spread[0]) for n in retina_cells]
        self._smooth += [self._gauss_matrix(n, spread[1]) for n in gaze_cells]

    @staticmethod
    def _gauss_matrix(n: int, sigma: float) -> np.ndarray:
        if sigma <= 0:
            return np.eye(n)
        i = np.arange(n)
        return np.exp(-0.5 * ((i[:, None] - i[None, :]) / sigma) ** 2)

    def set_naive(self, naive: tuple[float, float], fill: bool) -> None:
        """Remember the naive diagonal gains (signed) and, with ``fill``, reset the whole map to diag(naive)."""
        self.naive = naive
        if fill:
            self.W.fill(0.0)
            self.W[0, 0] = naive[0]
            self.W[1, 1] = naive[1]

    def terms_of(self, r: np.ndarray) -> np.ndarray:
        """z(r): the terms of the retinal offset r [cells] the gains multiply."""
        if self.quadratic is None:
            return np.asarray(r, dtype=float)
        x, y = float(r[0]), float(r[1])
        s = self.quadratic
        return np.array([x, y, x * x / s, x * y / s, y * y / s])

    def amplitude(self, M: np.ndarray, r: np.ndarray) -> np.ndarray:
        """The saccade amplitude (pan, tilt) [rad] the gains M give a target at retinal offset r: M z(r)."""
        return M @ self.terms_of(r)

    def _region(self, a: np.ndarray, b: np.ndarray) -> float:
        np.multiply.outer(a, b, out=self._P)
        return float(self._P.sum())

    def readout(self, a: np.ndarray, b: np.ndarray) -> np.ndarray | None:
        """The 2 x F gain matrix at the region a (x) b, or None when either field has no peak."""
        total = self._region(a, b)
        if total <= 1e-9:
            return None
        return np.tensordot(self.W, self._P, axes=4) / total

    def target_matrix(self, M: np.ndarray, r: np.ndarray, e: np.ndarray, r0: float) -> np.ndarray:
        """M*: the gain matrix the saccade from offset r, which left error e, should have had.

        An error larger than the offset the saccade started from (and than r0) is not this saccade's error (the
        object moved, another one was taken for it): it teaches nothing, M* = M."""
        if float(np.linalg.norm(e)) > max(float(np.linalg.norm(r)), r0):
            return M
        z = self.terms_of(r)
        return M + np.outer(M[:, :2] @ e, z) / (float(z @ z) + r0**2)

    def adapt(self, dt: float, c_adapt: float, M_star: np.ndarray, a: np.ndarray, b: np.ndarray) -> None:
        """One Euler step of the adaptation equation (nothing when the gate is closed or a field has no peak)."""
        if c_adapt <= 0.0 or not np.all(np.isfinite(M_star)):
            return
        if self._region(a, b) <= 1e-9:
            return
        # The region is the outer product a (x) b, so its smoothing is the outer product of a's and b's smoothings
        # (the four-index contraction, factored; both are non-negative, so the maximum factors too).
        G0, G1, G2, G3 = self._smooth
        sa, sb = G0 @ a @ G1.T, G2 @ b @ G3.T
        scale = (dt / self.tau) * c_adapt / (sa.max() * sb.max())
        S = np.multiply.outer(sa * scale, sb)
        self.W += (M_star[:, :, None, None, None, None] - self.W) * S
