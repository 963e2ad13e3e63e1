"""Interaction kernels: sums of separable Gaussians (Gauss, Mexican hat) plus global inhibition.

A kernel component is a_c * prod_k g(x_k; sigma_ck), with g a sampled Gaussian truncated at ``cutoff`` sigmas. With
``normalized`` (cedar's and COSIVINA's default) each 1-D factor sums to one, so a_c is the component's integral;
otherwise its peak. A Mexican hat is an excitatory component plus a broader inhibitory one (negative amplitude).
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

BORDERS = ("zero", "cyclic")


@dataclass(frozen=True)
class Gauss:
    """One separable Gaussian component: amplitude and one sigma per field dimension (a scalar broadcasts) [cells]."""

    amplitude: float
    sigma: float | tuple[float, ...]

    def sigmas(self, ndim: int) -> tuple[float, ...]:
        if isinstance(self.sigma, int | float):
            return (float(self.sigma),) * ndim
        return tuple(float(s) for s in self.sigma)


@dataclass(frozen=True)
class Kernel:
    """Lateral interaction w of Eq. (1): sum of Gaussian components; global inhibition is the field's g_glob."""

    components: tuple[Gauss, ...]
    cutoff: float = 5.0
    normalized: bool = True

    @staticmethod
    def gauss(amplitude: float, sigma: float | tuple[float, ...], **kw) -> Kernel:
        return Kernel((Gauss(amplitude, sigma),), **kw)

    @staticmethod
    def mexican_hat(
        a_exc: float, sigma_exc: float | tuple[float, ...], a_inh: float, sigma_inh: float | tuple[float, ...], **kw
    ) -> Kernel:
        """Local excitation a_exc (sigma_exc) minus broader inhibition a_inh (sigma_inh); a_inh >= 0."""
        return Kernel((Gauss(a_exc, sigma_exc), Gauss(-abs(a_inh), sigma_inh)), **kw)

    def validate(self, shape: tuple[int, ...], where: str) -> None:
        if not self.components:
            raise ValueError(f"{where}: kernel has no components")
        if not (self.cutoff > 0 and math.isfinite(self.cutoff)):
            raise ValueError(f"{where}: kernel cutoff must be positive, got {self.cutoff}")
        for i, c in enumerate(self.components):
            if not math.isfinite(c.amplitude):
                raise ValueError(f"{where}: kernel component {i} amplitude is not finite")
            s = c.sigmas(len(shape))
            if len(s) != len(shape):
                raise ValueError(f"{where}: kernel component {i} has {len(s)} sigmas for a {len(shape)}-D field")
            if any(not (x > 0 and math.isfinite(x)) for x in s):
                raise ValueError(f"{where}: kernel component {i} sigma must be positive, got {c.sigma}")


def radius(sigma: float, cutoff: float, size: int, border: str) -> int:
    """Half-width of the sampled kernel along one dimension of ``size`` cells.

    Taps farther than the field is long never matter with zero borders; with cyclic borders each offset is kept once.
    """
    r = math.ceil(cutoff * sigma)
    limit = size - 1 if border == "zero" else (size - 1) // 2
    return max(0, min(r, limit))


def taps_1d(sigma: float, r: int, normalized: bool) -> np.ndarray:
    """g(m) for m = -r..r."""
    m = np.arange(-r, r + 1, dtype=float)
    g = np.exp(-0.5 * (m / sigma) ** 2)
    if normalized:
        g /= g.sum()
    return g


def component_taps(
    kernel: Kernel, shape: Sequence[int], borders: Sequence[str]
) -> list[tuple[float, list[np.ndarray]]]:
    """Per component: its amplitude and one 1-D tap vector per dimension (the common sampled form of all backends)."""
    out = []
    for c in kernel.components:
        taps = []
        for sigma, n, border in zip(c.sigmas(len(shape)), shape, borders, strict=True):
            taps.append(taps_1d(sigma, radius(sigma, kernel.cutoff, n, border), kernel.normalized))
        out.append((c.amplitude, taps))
    return out


def toeplitz(taps: np.ndarray, n: int, border: str) -> np.ndarray:
    """Matrix T with (T @ x)[i] = sum_j g(i - j) x[j] on n cells, zero-padded or cyclic."""
    r = (len(taps) - 1) // 2
    T = np.zeros((n, n))
    i = np.arange(n)
    for m in range(-r, r + 1):
        j = i - m
        if border == "cyclic":
            T[i, j % n] += taps[m + r]
        else:
            ok = (j >= 0) & (j < n)
            T[i[ok], j[ok]] += taps[m + r]
    return T
