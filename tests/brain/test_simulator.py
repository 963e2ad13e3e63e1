"""Simulator mechanics: projections, memory traces, snapshot/restore, seeded noise, inputs."""

import numpy as np
import pytest

from brain.dnf import (
    Architecture,
    ExternalInput,
    Field,
    GaussInput,
    InputError,
    Kernel,
    MemoryTrace,
    Node,
    Projection,
    Simulator,
)


def noisy_network():
    arch = Architecture()
    arch.add(Field("u", (30, 20), kernel=Kernel.mexican_hat(8.0, 2.0, 3.0, 4.0), global_inhibition=-0.02, noise=0.5))
    arch.add(GaussInput("s", (30, 20), amplitude=6.0, center=(10.0, 8.0)))
    arch.add(Node("n", self_excitation=2.0, noise=0.3))
    arch.add(MemoryTrace("m", "u", tau_build=0.5, tau_decay=5.0))
    arch.connect("s", "u")
    arch.connect("u", "n", 0.05, projection=Projection((None, None)))
    arch.connect("m", "u", 1.0)
    return arch.build(dt=0.01)


def trajectory(sim, n=50):
    out = []
    for _ in range(n):
        sim.step()
        out.append(sim.activation("u").copy())
        out.append(sim.activation("n").copy())
    return out


def test_snapshot_restore_reproduces_a_trajectory_exactly():
    sim = Simulator(noisy_network(), seed=7)
    sim.run(30)
    snap = sim.snapshot()
    first = trajectory(sim)
    sim.run(17)  # wander off
    sim.set_gauss("s", center=(20.0, 3.0))
    sim.restore(snap)
    second = trajectory(sim)
    assert all(np.array_equal(a, b) for a, b in zip(first, second, strict=True))


def test_same_seed_same_noise_other_seed_other_noise():
    a = trajectory(Simulator(noisy_network(), seed=3))
    b = trajectory(Simulator(noisy_network(), seed=3))
    c = trajectory(Simulator(noisy_network(), seed=4))
    assert all(np.array_equal(x, y) for x, y in zip(a, b, strict=True))
    assert not np.array_equal(a[-2], c[-2])


def test_noise_has_the_euler_maruyama_variance():
    arch = Architecture()
    arch.add(Field("u", (4000,), h=0.0, tau=0.1, noise=0.2))
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.step()
    # One step from u = h = 0: u = q sqrt(dt) / tau * xi
    assert np.std(sim.activation("u")) == pytest.approx(0.2 * np.sqrt(0.01) / 0.1, rel=0.05)


def projected(proj, src_shape, tgt_shape, values):
    arch = Architecture()
    arch.add(ExternalInput("x", src_shape))
    arch.add(Field("t", tgt_shape, h=0.0, tau=0.02))
    arch.connect("x", "t", 2.0, projection=proj)
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.set_input("x", values)
    sim.run(200)  # relaxes to u = 2 * projected input (no kernel, h = 0)
    return sim.activation("t") / 2.0


def test_projection_sum_contraction_and_transpose():
    v = np.random.default_rng(0).random((3, 4, 5))
    got = projected(Projection((2, None, 0), "sum"), (3, 4, 5), (5, 6, 3), v)
    expect = np.broadcast_to(v.sum(axis=1).T[:, None, :], (5, 6, 3))
    assert np.allclose(got, expect)


@pytest.mark.parametrize("how", ["sum", "max"])
@pytest.mark.parametrize(
    "dims, tgt_shape, axes",
    [
        ((0, 1, None), (3, 4), (2,)),  # trailing dimensions: a matrix-vector product, or rows of a transposed buffer
        ((0, None, None), (3,), (1, 2)),
        ((None, None, 0), (5,), (0, 1)),  # leading ones (a sum by a matrix-vector product too)
        ((0, None, 1), (3, 5), (1,)),  # a middle one (numpy's reduction)
    ],
)
def test_projection_contracts_leading_trailing_and_middle_dimensions(how, dims, tgt_shape, axes):
    v = np.random.default_rng(2).random((3, 4, 5))
    got = projected(Projection(dims, how), (3, 4, 5), tgt_shape, v)
    kept = [d for d in dims if d is not None]
    reduced = v.sum(axis=axes) if how == "sum" else v.max(axis=axes)
    assert np.allclose(got, np.transpose(reduced, np.argsort(np.argsort(kept))))


def test_a_max_over_hue_follows_its_source_from_step_to_step():
    """The perceptual field's case: float32, contracted over its trailing axis every step; a new input is seen."""
    arch = Architecture()
    arch.add(ExternalInput("x", (6, 5, 16), precision="single"))
    arch.add(Field("t", (6, 5), tau=0.02, h=0.0))
    arch.connect("x", "t", 1.0, projection=Projection((0, 1, None), "max"))
    sim = Simulator(arch.build(dt=0.01))
    rng = np.random.default_rng(4)
    for _ in range(2):
        v = rng.random((6, 5, 16)).astype(np.float32)
        sim.set_input("x", v)
        sim.run(200)
        assert np.allclose(sim.activation("t"), v.max(axis=2), atol=1e-6)


def test_a_field_summed_into_a_node_also_through_an_fft_field():
    """Full sums to a node, from a field whose output is contiguous (direct) and one whose output is a window into
    its transform buffer (FFT): both are the sum of the output."""
    for method in ("direct", "fft"):
        arch = Architecture()
        arch.add(GaussInput("s", (20, 12), amplitude=4.0, center=(6.0, 5.0), sigma=2.0))
        arch.add(Field("f", (20, 12), tau=0.02, h=-2.0, kernel=Kernel.gauss(2.0, 1.5), convolution=method))
        arch.add(Node("n", h=0.0, tau=0.02))
        arch.connect("s", "f")
        arch.connect("f", "n", 0.1, projection=Projection((None, None)))
        sim = Simulator(arch.build(dt=0.01))
        sim.run(300)
        assert float(sim.activation("n")) == pytest.approx(0.1 * float(sim.output("f").sum()), rel=1e-6), method


def test_projection_max_contraction_to_a_node():
    v = np.random.default_rng(1).random((6, 7))
    arch = Architecture()
    arch.add(ExternalInput("x", (6, 7)))
    arch.add(Node("n", h=0.0, tau=0.02))
    arch.connect("x", "n", 1.0, projection=Projection((None, None), "max"))
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("x", v)
    sim.run(200)
    assert float(sim.activation("n")) == pytest.approx(v.max())


def test_projection_expansion_from_1d_to_2d():
    v = np.arange(5.0)
    got = projected(Projection((1,)), (5,), (3, 5), v)
    assert np.allclose(got, np.broadcast_to(v, (3, 5)))


@pytest.mark.parametrize("borders", ["zero", "cyclic"])
def test_a_connection_kernel_smooths_with_the_target_fields_borders(borders):
    """An input at the first cell, smoothed by a connection's normalised Gaussian: on a cyclic field it wraps onto
    the last cells and keeps its whole integral; on a zero-border field nothing wraps and the far half of the
    kernel falls off the edge."""
    n = 12
    arch = Architecture()
    arch.add(ExternalInput("x", (n,)))
    arch.add(Field("t", (n,), h=0.0, tau=0.02, borders=borders))
    arch.connect("x", "t", 3.0, kernel=Kernel.gauss(1.0, 1.0))
    sim = Simulator(arch.build(dt=0.01), seed=0)
    impulse = np.zeros(n)
    impulse[0] = 1.0
    sim.set_input("x", impulse)
    sim.run(200)  # relaxes to u = 3 * smoothed input
    got = sim.activation("t") / 3.0
    assert got[1] == pytest.approx(np.exp(-0.5) * got[0], rel=1e-3)  # a unit-sigma Gaussian, one cell off
    if borders == "cyclic":
        assert got[-1] == pytest.approx(got[1], rel=1e-9)
        assert got.sum() == pytest.approx(1.0, rel=1e-9)
    else:
        assert abs(got[-1]) < 1e-12
        assert 0.55 < got.sum() < 0.75


def test_node_boost_expands_over_a_field_and_gates_a_connection():
    arch = Architecture()
    arch.add(ExternalInput("boost", ()))
    arch.add(ExternalInput("pattern", (10,)))
    arch.add(Field("f", (10,), h=0.0, tau=0.02))
    arch.connect("boost", "f", 1.0)
    arch.connect("pattern", "f", 1.0, gate="boost")
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("pattern", np.arange(10.0))
    sim.run(100)
    assert np.allclose(sim.activation("f"), 0.0)
    sim.set_input("boost", 2.0)
    sim.run(200)
    assert np.allclose(sim.activation("f"), 2.0 + 2.0 * np.arange(10.0))


def test_a_gate_below_its_floor_switches_the_coupling_off_entirely():
    arch = Architecture()
    arch.add(ExternalInput("gate", ()))
    arch.add(ExternalInput("pattern", (10,)))
    arch.add(Field("floored", (10,), h=0.0, tau=0.02))
    arch.add(Field("plain", (10,), h=0.0, tau=0.02))
    arch.connect("pattern", "floored", 1.0, gate="gate", gate_floor=0.01)
    arch.connect("pattern", "plain", 1.0, gate="gate")
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("pattern", np.arange(10.0))
    sim.set_input("gate", 0.005)  # a node's resting tail: the plain coupling passes it on, the floored one does not
    sim.run(200)
    assert np.allclose(sim.activation("floored"), 0.0)
    assert np.allclose(sim.activation("plain"), 0.005 * np.arange(10.0))
    sim.set_input("gate", 0.5)
    sim.run(200)
    assert np.allclose(sim.activation("floored"), 0.5 * np.arange(10.0))


def test_memory_trace_builds_where_active_and_decays_elsewhere():
    arch = Architecture()
    arch.add(Field("u", (40,), h=-5.0, kernel=Kernel.mexican_hat(4.0, 2.0, 1.5, 4.0)))
    arch.add(GaussInput("s", (40,), amplitude=8.0, center=(10.0,), sigma=2.0))
    arch.add(MemoryTrace("m", "u", tau_build=0.2, tau_decay=1.0))
    arch.connect("s", "u")
    sim = Simulator(arch.build(dt=0.01))
    sim.run(300)
    p = sim.output("m").copy()
    assert p[10] > 0.9 and p[30] < 1e-3
    sim.set_gauss("s", amplitude=0.0)
    sim.run(300)
    assert sim.output("m")[10] < 0.1 * p[10]


def test_set_input_rejects_bad_values_and_keeps_the_old_ones():
    arch = Architecture()
    arch.add(ExternalInput("x", (3,)))
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("x", [1.0, 2.0, 3.0])
    with pytest.raises(InputError, match="'x'.*shape"):
        sim.set_input("x", [1.0, 2.0])
    with pytest.raises(InputError, match="'x'.*NaN"):
        sim.set_input("x", [1.0, np.nan, 3.0])
    with pytest.raises(InputError, match="unknown element 'y'"):
        sim.set_input("y", 1.0)
    for bad in (float("nan"), float("-inf")):
        with pytest.raises(InputError, match="'x'.*NaN"):
            sim.set_input("x", bad)
    assert np.array_equal(sim.output("x"), [1.0, 2.0, 3.0])
    sim.set_input("x", 2)  # a plain scalar fills the whole input, as a float
    assert sim.output("x").dtype == float and np.array_equal(sim.output("x"), [2.0, 2.0, 2.0])
    sim.set_input("x", True)
    assert sim.output("x").dtype == float and np.array_equal(sim.output("x"), [1.0, 1.0, 1.0])


def test_a_gauss_input_is_the_formula_on_every_cell_with_wrap_on_cyclic_dimensions():
    shape, centre, sigma = (7, 5, 8), (2.3, 4.1, 0.6), (1.5, 2.0, 1.2)
    arch = Architecture()
    arch.add(GaussInput("g", shape, amplitude=3.0, center=centre, sigma=sigma, borders=("zero", "zero", "cyclic")))
    sim = Simulator(arch.build(dt=0.01))
    i, j, k = np.meshgrid(*[np.arange(n) for n in shape], indexing="ij")
    dk = np.minimum(np.abs(k - centre[2]), 8 - np.abs(k - centre[2]))  # the shorter way round the hue circle
    expect = 3.0 * np.exp(
        -0.5 * (((i - centre[0]) / sigma[0]) ** 2 + ((j - centre[1]) / sigma[1]) ** 2 + (dk / sigma[2]) ** 2)
    )
    assert np.allclose(sim.output("g"), expect, rtol=1e-12, atol=0.0)
    sim.set_gauss("g", center=(5.0, 0.0, 7.5))  # moved: cell (5, 0, 7) and its wrapped neighbour 0 carry the peak
    out = sim.output("g")
    assert out[5, 0, 7] == pytest.approx(3.0 * np.exp(-0.5 * (0.5 / 1.2) ** 2))
    assert out[5, 0, 0] == pytest.approx(out[5, 0, 7])
    assert out[5, 0, 3] == pytest.approx(out[5, 0, 4]) and out[5, 0, 3] < 0.2 * out[5, 0, 7]  # 3.5 cells either way


def test_pattern_weights_the_source_cell_by_cell_before_projecting():
    v = np.random.default_rng(3).random((4, 5, 6))
    w = np.random.default_rng(4).random((4, 5, 6))
    arch = Architecture()
    arch.add(ExternalInput("x", (4, 5, 6)))
    arch.add(ExternalInput("w", (4, 5, 6)))
    arch.add(Field("t", (6,), h=0.0, tau=0.02))
    arch.connect("x", "t", 1.0, projection=Projection((None, None, 0)), pattern="w")
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("x", v)
    sim.set_input("w", w)
    sim.run(200)
    assert np.allclose(sim.activation("t"), (v * w).sum(axis=(0, 1)))


def test_a_single_precision_field_runs_in_float32_and_follows_the_double_one():
    """The same field in both precisions, fed through a single-precision input: float32 buffers, a peak in both at
    the stimulus, and activations that differ by float32 rounding only."""

    def build(precision):
        arch = Architecture()
        arch.add(ExternalInput("cam", (30, 20, 8), precision=precision))
        arch.add(
            Field(
                "p",
                (30, 20, 8),
                tau=0.05,
                kernel=Kernel.gauss(3.0, (1.5, 1.5, 1.0)),
                global_inhibition=-0.01,
                borders=("zero", "zero", "cyclic"),
                precision=precision,
            )
        )
        arch.add(Field("t", (30, 20), kernel=Kernel.gauss(8.0, 1.5)))
        arch.connect("cam", "p", 5.0)
        arch.connect("p", "t", 6.0, projection=Projection((0, 1, None)))
        return Simulator(arch.build(dt=0.01), seed=0)

    cam = np.zeros((30, 20, 8))
    cam[10:13, 5:8, 3] = 1.2
    runs = {}
    for precision in ("double", "single"):
        sim = build(precision)
        sim.set_input("cam", cam)
        for _ in range(60):
            sim.step()
        runs[precision] = sim
    single, double = runs["single"], runs["double"]
    assert single.activation("p").dtype == np.float32 and single.output("cam").dtype == np.float32
    assert double.activation("p").dtype == np.float64
    for sim in (single, double):
        assert np.unravel_index(np.argmax(sim.output("p")), (30, 20, 8)) == (11, 6, 3)
        assert sim.output("p").max() > 0.9 and sim.output("t")[11, 6] > 0.9
    diff = np.max(np.abs(single.activation("p") - double.activation("p")))
    assert 0.0 < diff < 1e-4


def test_node_inputs_are_summed_one_connection_at_a_time_in_declaration_order():
    """Many node-to-node connections (gated, floored, from inputs and fields, several per target): every step is bit
    for bit the Euler step of the inputs summed in the order they were declared."""
    rng = np.random.default_rng(3)
    names = [f"n{i}" for i in range(7)]
    arch = Architecture()
    for i, n in enumerate(names):
        arch.add(Node(n, tau=0.05 + 0.01 * i, h=-2.0 + 0.3 * i, self_excitation=float(i % 3)))
    arch.add(ExternalInput("x", ()))
    arch.add(GaussInput("g", (8,), amplitude=3.0, center=(4.0,)))
    arch.add(Field("f", (8,), h=-1.0))
    arch.connect("g", "f")
    conns = []
    for _ in range(40):
        src = str(rng.choice(names + ["x", "f"]))
        tgt = str(rng.choice(names))
        # weights over six decades: the rounding of each sum then depends on the order of its terms
        w = float(rng.choice([-1.0, 1.0]) * 10.0 ** rng.uniform(-3.0, 3.0))
        gate = str(rng.choice(names)) if rng.random() < 0.3 else None
        floor = 0.2 if gate is not None and rng.random() < 0.5 else 0.0
        proj = Projection((None,), "max") if src == "f" else None  # max: exact, whatever the order
        arch.connect(src, tgt, w, projection=proj, gate=gate, gate_floor=floor)
        conns.append((src, tgt, w, gate, floor))
    sim = Simulator(arch.build(dt=0.01))
    sim.set_input("x", 0.7)
    for _ in range(20):
        out = {n: float(sim.output(n)) for n in names}
        out["x"], out["f"] = 0.7, float(np.max(sim.output("f")))
        u = {n: float(sim.activation(n)) for n in names}
        acc = {n: arch.elements[n].self_excitation * out[n] for n in names}
        for src, tgt, w, gate, floor in conns:
            if gate is not None:
                if out[gate] < floor:
                    continue
                w *= out[gate]
            acc[tgt] += w * out[src]
        sim.step()
        for n in names:
            spec = arch.elements[n]
            assert float(sim.activation(n)) == u[n] + (acc[n] - u[n] + spec.h) * (0.01 / spec.tau), n
