"""Separable convolution of a field's output with a kernel, by direct (Toeplitz) products or by FFT.

Both backends compute exactly the same sampled convolution, out[i] = sum_j w(i - j) src[j], with zero padding or cyclic
wrap per dimension, so they agree to rounding; :func:`make_convolver` picks the cheaper one from a cost model.

- direct: per Gaussian component and dimension, one matrix product with the dimension's banded Toeplitz matrix
  (BLAS does the work; cost ~ N * n_k per component and dimension);
- fft: one real FFT of the (zero-padded) field, a product with the precomputed kernel spectrum of all components,
  one inverse FFT (FFTW plans made once; cost ~ N_pad log N_pad whatever the number of components).
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence

import numpy as np
import pyfftw

from brain.dnf.kernels import BORDERS, Kernel, component_taps, toeplitz

METHODS = ("auto", "direct", "fft")

# Cost model, fitted on a 2-core x86-64 machine (OpenBLAS dgemm, FFTW r2c/c2r): seconds per unit and per call.
_DIRECT_PER_MAC = 2.6e-11
_DIRECT_PER_CALL = 2.0e-6
_FFT_PER_NLOGN_SMALL = 4.5e-10  # padded grids up to _FFT_CACHE_POINTS fit in cache
_FFT_PER_NLOGN_LARGE = 8.0e-10
_FFT_CACHE_POINTS = 16384
_FFT_PER_CALL = 3.0e-6


def fast_length(n: int) -> int:
    """Smallest 7-smooth integer >= n (sizes FFTW transforms quickly)."""
    m = n
    while True:
        k = m
        for p in (2, 3, 5, 7):
            while k % p == 0:
                k //= p
        if k == 1:
            return m
        m += 1


def _apply_along(T: np.ndarray, Tt: np.ndarray, x: np.ndarray, axis: int, out: np.ndarray) -> None:
    """out = x convolved along ``axis`` by the Toeplitz matrix T (Tt = T transposed, contiguous).

    x and out are C-contiguous, so viewing them as (before, n_axis, after) is free and the product is one batched
    GEMM; along the last axis it is a single GEMM with Tt.
    """
    n = x.shape[axis]
    if axis == x.ndim - 1:
        np.matmul(x.reshape(-1, n), Tt, out=out.reshape(-1, n))
        return
    before = math.prod(x.shape[:axis])
    view = (before, n, -1) if before > 1 else (n, -1)
    np.matmul(T, x.reshape(view), out=out.reshape(view))


class DirectConvolver:
    """Separable direct convolution: for each component, one Toeplitz product per dimension."""

    method = "direct"

    def __init__(self, shape: tuple[int, ...], kernel: Kernel, borders: Sequence[str], dtype=np.float64):
        self.shape = shape
        self._mats: list[list[tuple[np.ndarray, np.ndarray]]] = []
        for amplitude, taps in component_taps(kernel, shape, borders):
            mats = [toeplitz(t, n, b) for t, n, b in zip(taps, shape, borders, strict=True)]
            mats[0] = mats[0] * amplitude
            self._mats.append([(T.astype(dtype), np.ascontiguousarray(T.T, dtype=dtype)) for T in mats])
        self._a = np.empty(shape, dtype)
        self._b = np.empty(shape, dtype)
        self._c = np.empty(shape, dtype)

    def __call__(self, src: np.ndarray, out: np.ndarray) -> np.ndarray:
        ndim = len(self.shape)
        for ci, mats in enumerate(self._mats):
            cur = src
            for axis, (T, Tt) in enumerate(mats):
                last = axis == ndim - 1
                dst = (out if ci == 0 else self._c) if last else (self._a if cur is not self._a else self._b)
                _apply_along(T, Tt, cur, axis, dst)
                cur = dst
            if ci > 0:
                np.add(out, self._c, out=out)
        return out


class FftConvolver:
    """FFT convolution with a precomputed kernel spectrum; zero borders are padded to avoid wrap-around."""

    method = "fft"

    def __init__(self, shape: tuple[int, ...], kernel: Kernel, borders: Sequence[str], dtype=np.float64):
        self.shape = shape
        real, cplx = (np.float32, np.complex64) if np.dtype(dtype) == np.float32 else (np.float64, np.complex128)
        comps = component_taps(kernel, shape, borders)
        rmax = [max((len(taps[k]) - 1) // 2 for _, taps in comps) for k in range(len(shape))]
        self.padded = tuple(
            n if b == "cyclic" else fast_length(n + r) for n, b, r in zip(shape, borders, rmax, strict=True)
        )
        spec_shape = self.padded[:-1] + (self.padded[-1] // 2 + 1,)
        spectrum = np.zeros(spec_shape, dtype=complex)
        for amplitude, taps in comps:
            factor: np.ndarray = np.array(amplitude, dtype=complex)
            for k, t in enumerate(taps):
                L = self.padded[k]
                wrapped = np.zeros(L)
                r = (len(t) - 1) // 2
                np.add.at(wrapped, np.arange(-r, r + 1) % L, t)
                f = np.fft.rfft(wrapped) if k == len(shape) - 1 else np.fft.fft(wrapped)
                factor = np.multiply.outer(factor, f)
            spectrum += factor
        # FFTW's inverse is unnormalised; fold 1/N into the spectrum. The kernel is even, so its spectrum is real:
        # multiply the interleaved (re, im) pairs by one real factor each.
        self._spectrum = np.ascontiguousarray((spectrum.real / math.prod(self.padded))[..., None], dtype=real)
        self._in = pyfftw.zeros_aligned(self.padded, dtype=real)
        self._spec = pyfftw.empty_aligned(spec_shape, dtype=cplx)
        self._out = pyfftw.empty_aligned(self.padded, dtype=real)
        axes = tuple(range(len(shape)))
        # FFTW_ESTIMATE: the same plan in every process, hence bit-identical results for a seed.
        self._fwd = pyfftw.FFTW(self._in, self._spec, axes=axes, flags=("FFTW_ESTIMATE",), threads=1)
        self._bwd = pyfftw.FFTW(
            self._spec,
            self._out,
            axes=axes,
            direction="FFTW_BACKWARD",
            flags=("FFTW_ESTIMATE", "FFTW_DESTROY_INPUT"),
            threads=1,
        )
        self._spec_pairs = self._spec.view(real).reshape(spec_shape + (2,))
        window = tuple(slice(0, n) for n in shape)
        # A field may write its output straight into in_view and read the result from out_view (no copies).
        self.in_view = self._in[window]
        self.out_view = self._out[window]

    def __call__(self, src: np.ndarray, out: np.ndarray) -> np.ndarray:
        if src is not self.in_view:
            np.copyto(self.in_view, src)  # the padding stays zero
        self._fwd.execute()
        np.multiply(self._spec_pairs, self._spectrum, out=self._spec_pairs)
        self._bwd.execute()
        if out is not self.out_view:
            np.copyto(out, self.out_view)
        return out


def estimated_cost(method: str, shape: tuple[int, ...], kernel: Kernel, borders: Sequence[str]) -> float:
    """Rough seconds per call of a backend (the model :func:`make_convolver` chooses by)."""
    n_total = math.prod(shape)
    if method == "direct":
        per_comp = sum(n_total * n for n in shape)
        return len(kernel.components) * (per_comp * _DIRECT_PER_MAC + len(shape) * _DIRECT_PER_CALL)
    rmax = [
        max(math.ceil(kernel.cutoff * max(c.sigmas(len(shape))[k] for c in kernel.components)), 0)
        for k in range(len(shape))
    ]
    padded = [
        n if b == "cyclic" else fast_length(n + min(r, n - 1)) for n, b, r in zip(shape, borders, rmax, strict=True)
    ]
    n_pad = math.prod(padded)
    per = _FFT_PER_NLOGN_SMALL if n_pad <= _FFT_CACHE_POINTS else _FFT_PER_NLOGN_LARGE
    return n_pad * math.log2(max(n_pad, 2)) * per + _FFT_PER_CALL


def make_convolver(
    shape: tuple[int, ...], kernel: Kernel, borders: Sequence[str], method: str = "auto", dtype=np.float64
):
    """A callable ``conv(src, out)``; ``method`` is "direct", "fft" or "auto" (the cheaper by the cost model);
    ``dtype`` float64 or float32 (the field's precision)."""
    if method not in METHODS:
        raise ValueError(f"convolution method must be one of {METHODS}, got {method!r}")
    for b in borders:
        if b not in BORDERS:
            raise ValueError(f"border must be one of {BORDERS}, got {b!r}")
    if method == "auto":
        method = min(("direct", "fft"), key=lambda m: estimated_cost(m, shape, kernel, borders))
    cls = DirectConvolver if method == "direct" else FftConvolver
    return cls(shape, kernel, borders, dtype)


def naive_convolve(src: np.ndarray, kernel: Kernel, borders: Sequence[str]) -> np.ndarray:
    """Reference: the full (non-separable) sampled kernel summed over every offset. Slow; for tests and baselines."""
    shape = src.shape
    comps = component_taps(kernel, shape, borders)
    radii = [max((len(taps[k]) - 1) // 2 for _, taps in comps) for k in range(len(shape))]
    full = np.zeros([2 * r + 1 for r in radii])
    for amplitude, taps in comps:
        comp = np.array(amplitude)
        for t, r in zip(taps, radii, strict=True):
            pad = r - (len(t) - 1) // 2
            comp = np.multiply.outer(comp, np.pad(t, (pad, pad)))
        full += comp
    radii = [(n - 1) // 2 for n in full.shape]
    out = np.zeros(shape)
    for offset in itertools.product(*[range(-r, r + 1) for r in radii]):
        w = full[tuple(o + r for o, r in zip(offset, radii, strict=True))]
        if w == 0.0:
            continue
        shifted = src
        for axis, (o, b) in enumerate(zip(offset, borders, strict=True)):
            shifted = _shift(shifted, o, axis, b)
        out += w * shifted
    return out


def _shift(x: np.ndarray, o: int, axis: int, border: str) -> np.ndarray:
    """y[i] = x[i - o] along axis (zero outside, or wrapped)."""
    if o == 0:
        return x
    if border == "cyclic":
        return np.roll(x, o, axis=axis)
    y = np.zeros_like(x)
    n = x.shape[axis]
    if abs(o) >= n:
        return y
    dst = [slice(None)] * x.ndim
    src = [slice(None)] * x.ndim
    dst[axis] = slice(o, None) if o > 0 else slice(0, n + o)
    src[axis] = slice(0, n - o) if o > 0 else slice(-o, None)
    y[tuple(dst)] = x[tuple(src)]
    return y
