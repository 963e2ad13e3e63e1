"""Direct (Toeplitz) and FFT convolution agree with each other and with a naive non-separable sum."""

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from brain.dnf.convolution import DirectConvolver, FftConvolver, make_convolver, naive_convolve
from brain.dnf.kernels import Kernel

SHAPES = [(37,), (21, 18), (11, 9, 8), (7, 6, 8, 5)]


@pytest.mark.parametrize("shape", SHAPES, ids=lambda s: f"{len(s)}d")
@pytest.mark.parametrize("border", ["zero", "cyclic"])
def test_fft_and_direct_agree(shape, border):
    rng = np.random.default_rng(len(shape))
    kernel = Kernel.mexican_hat(2.0, 1.5, 1.0, 3.0)
    borders = [border] * len(shape)
    src = rng.random(shape)
    direct = DirectConvolver(shape, kernel, borders)(src, np.empty(shape))
    fft = FftConvolver(shape, kernel, borders)(src, np.empty(shape))
    assert np.max(np.abs(direct - fft)) < 1e-9
    assert np.max(np.abs(direct - naive_convolve(src, kernel, borders))) < 1e-9


@settings(max_examples=25, deadline=None)
@given(
    shape=st.lists(st.integers(2, 12), min_size=1, max_size=3).map(tuple),
    sigmas=st.lists(st.floats(0.3, 6.0), min_size=2, max_size=2),
    borders=st.lists(st.sampled_from(["zero", "cyclic"]), min_size=3, max_size=3),
    seed=st.integers(0, 2**16),
)
def test_backends_agree_on_random_shapes_and_mixed_borders(shape, sigmas, borders, seed):
    borders = borders[: len(shape)]
    kernel = Kernel.mexican_hat(1.0, sigmas[0], 0.5, sigmas[1], normalized=False)
    src = np.random.default_rng(seed).standard_normal(shape)
    ref = naive_convolve(src, kernel, borders)
    for backend in (DirectConvolver, FftConvolver):
        got = backend(shape, kernel, borders)(src, np.empty(shape))
        assert np.max(np.abs(got - ref)) < 1e-9


def test_convolution_of_a_point_is_the_kernel():
    shape = (31,)
    src = np.zeros(shape)
    src[15] = 1.0
    kernel = Kernel.gauss(1.0, 2.0, normalized=False)
    out = make_convolver(shape, kernel, ["zero"])(src, np.empty(shape))
    x = np.arange(31) - 15
    assert np.allclose(out, np.exp(-0.5 * (x / 2.0) ** 2) * (np.abs(x) <= 10))


def test_cyclic_border_wraps_and_zero_border_does_not():
    shape = (20,)
    src = np.zeros(shape)
    src[0] = 1.0
    kernel = Kernel.gauss(1.0, 1.0, normalized=False)
    cyc = make_convolver(shape, kernel, ["cyclic"])(src, np.empty(shape))
    zero = make_convolver(shape, kernel, ["zero"])(src, np.empty(shape))
    assert cyc[19] == pytest.approx(np.exp(-0.5))
    assert zero[19] == 0.0


def test_auto_picks_fft_for_large_cyclic_and_direct_for_padded_3d():
    # Clear-cut cases (measured here: 60 vs 115 us, and 480 vs 1240 us); the ratios do not depend on the machine much.
    hat = Kernel.mexican_hat(1, 3, 0.5, 6)
    assert make_convolver((100, 100), hat, ["cyclic"] * 2).method == "fft"
    assert make_convolver((64, 48, 16), hat, ["zero", "zero", "cyclic"]).method == "direct"


def test_normalized_kernel_integrates_to_its_amplitude():
    shape = (61, 61)
    src = np.ones(shape)
    out = make_convolver(shape, Kernel.gauss(2.5, 3.0), ["cyclic"] * 2)(src, np.empty(shape))
    assert np.allclose(out, 2.5)


@pytest.mark.parametrize("backend", [DirectConvolver, FftConvolver])
def test_single_precision_backends_compute_in_float32_to_its_rounding(backend):
    shape, borders = (64, 48, 16), ("zero", "zero", "cyclic")  # the perceptual field's
    kernel = Kernel.gauss(3.0, (1.5, 1.5, 1.0))
    src = np.random.default_rng(3).random(shape)
    ref = naive_convolve(src, kernel, borders)
    out = np.empty(shape, np.float32)
    got = backend(shape, kernel, borders, np.float32)(src.astype(np.float32), out)
    assert got.dtype == np.float32
    err = np.max(np.abs(got - ref)) / np.max(np.abs(ref))
    assert 1e-9 < err < 1e-5  # float32 rounding, not float64's (which stays below 1e-12), and nothing worse
