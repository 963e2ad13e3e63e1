"""Speed of the DNF engine: field steps and the 4-D Hebbian coupling, each against a naive same-run baseline."""

from __future__ import annotations

import numpy as np

from benchmarks.timing import Figure, figure_ms
from brain.dnf import Architecture, ExternalInput, Field, GaussInput, HebbianCoupling, Kernel, Simulator
from brain.dnf.kernels import component_taps


def _field_sim(shape, kernel, borders) -> Simulator:
    arch = Architecture()
    arch.add(Field("u", shape, h=-5.0, kernel=kernel, global_inhibition=-0.01, borders=borders))
    arch.add(GaussInput("s", shape, amplitude=6.0, center=tuple(n / 3 for n in shape), sigma=3.0))
    arch.connect("s", "u")
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.run(50)
    return sim


def _numpy_fft_step(shape, kernel, borders):
    """The same Euler step done the plain way: numpy's (unplanned, allocating) FFT on the padded field."""
    comps = component_taps(kernel, shape, borders)
    padded = [
        n if b == "cyclic" else n + (len(comps[0][1][k]) - 1) // 2 + (len(comps[-1][1][k]) - 1) // 2
        for k, (n, b) in enumerate(zip(shape, borders, strict=True))
    ]
    full = np.zeros(padded)
    for amplitude, taps in comps:
        comp = np.array(amplitude)
        for k, t in enumerate(taps):
            w = np.zeros(padded[k])
            r = (len(t) - 1) // 2
            np.add.at(w, np.arange(-r, r + 1) % padded[k], t)
            comp = np.multiply.outer(comp, w)
        full += comp
    spectrum = np.fft.rfftn(full)
    u = np.full(shape, -5.0)
    stim = np.random.default_rng(0).random(shape)
    window = tuple(slice(0, n) for n in shape)

    def step():
        nonlocal u
        f = 1.0 / (1.0 + np.exp(-4.0 * u))
        conv = np.fft.irfftn(np.fft.rfftn(f, s=padded) * spectrum, s=padded)[window]
        u = u + 0.1 * (-u - 5.0 + conv - 0.01 * f.sum() + stim)

    return step


def _coupling_sim(n: int) -> Simulator:
    arch = Architecture()
    for name, centre in (("gaze", (n / 3, n / 2)), ("hand", (n / 2, 2 * n / 3))):
        arch.add(Field(name, (n, n), h=-5.0, kernel=Kernel.mexican_hat(4.0, 2.0, 1.5, 4.0)))
        arch.add(GaussInput(f"{name}_in", (n, n), amplitude=7.0, center=centre, sigma=2.0))
        arch.connect(f"{name}_in", name)
    arch.add(ExternalInput("c_learn", (), initial=1.0))
    arch.add(HebbianCoupling("map", "gaze", "hand", tau_learn=0.5, gate="c_learn"))
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.run(50)
    return sim


def run(quick: bool = False) -> dict[str, Figure]:
    n = 200 if quick else 2000
    hat = Kernel.mexican_hat(1.5, 3.0, 0.75, 6.0)
    out: dict[str, Figure] = {}

    for label, borders in (("", ("cyclic", "cyclic")), ("_zero", ("zero", "zero"))):
        sim = _field_sim((100, 100), hat, borders)
        out[f"dnf.field2d_100x100{label}.step"] = figure_ms(
            sim.step,
            n,
            target=0.15 if not label else None,
            baseline=("numpy.fft step", _numpy_fft_step((100, 100), hat, borders), n // 4),
        )

    hat3 = Kernel.mexican_hat(1.5, (3.0, 3.0, 1.5), 0.75, (6.0, 6.0, 3.0))
    borders3 = ("zero", "zero", "cyclic")
    sim = _field_sim((64, 48, 16), hat3, borders3)
    out["dnf.field3d_64x48x16.step"] = figure_ms(
        sim.step,
        n // 4,
        target=1.0,
        baseline=("numpy.fft step", _numpy_fft_step((64, 48, 16), hat3, borders3), n // 20),
    )

    sim = _coupling_sim(30)
    coupling = sim._couplings["map"]  # the run-time object: time the read-out and learning step alone
    W64 = coupling.W.astype(float).reshape(30, 30, 30, 30)
    f_pre = sim.output("gaze")
    out["dnf.coupling4d_30.readout"] = figure_ms(
        coupling.readout,
        n,
        target=0.1,
        baseline=("float64 einsum", lambda: np.einsum("ab,abcd->cd", f_pre, W64), n // 4),
    )
    f_post = sim.output("hand")

    def dense_learn():
        P = np.multiply.outer(f_pre, f_post)
        W64[...] += 0.02 * P * (P - W64)
        np.einsum("ab,abcd->cd", f_pre, W64)

    def learn():
        coupling.readout()
        coupling.learn()

    out["dnf.coupling4d_30.learn"] = figure_ms(
        learn, n, target=0.5, baseline=("dense float64 update + einsum", dense_learn, n // 20)
    )
    return out
