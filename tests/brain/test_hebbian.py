"""Eq. (2): Hebbian weights between two 2-D fields (a 4-D map) converge inside the gated region only."""

import numpy as np
import pytest

from brain.dnf import (
    Architecture,
    ExternalInput,
    Field,
    GaussInput,
    HebbianCoupling,
    Kernel,
    Node,
    Simulator,
)

PRE, POST = (9, 8), (7, 6)


def two_fields() -> Architecture:
    """A gaze and a hand field, each holding a peak from its own Gaussian input, and the learning gate c_learn."""
    arch = Architecture()
    for name, shape, centre in (("gaze", PRE, (4.0, 3.0)), ("hand", POST, (2.0, 4.0))):
        arch.add(Field(name, shape, h=-5.0, kernel=Kernel.mexican_hat(4.0, 1.0, 1.5, 2.0)))
        arch.add(GaussInput(f"{name}_in", shape, amplitude=7.0, center=centre, sigma=1.5))
        arch.connect(f"{name}_in", name)
    arch.add(ExternalInput("c_learn", ()))
    return arch


def coupled(tau_learn=0.5, threshold=0.01, readout="post", gate_floor=0.0):
    arch = two_fields()
    arch.add(
        HebbianCoupling(
            "map",
            "gaze",
            "hand",
            tau_learn=tau_learn,
            gate="c_learn",
            threshold=threshold,
            readout=readout,
            gate_floor=gate_floor,
        )
    )
    return Simulator(arch.build(dt=0.01), seed=0)


def _full_readout(sim, W, readout):
    """The read-out computed in full from the weights W: sum over the other field's whole output."""
    if readout == "post":
        return np.einsum("ab,abcd->cd", sim.output("gaze"), W)
    return np.einsum("cd,abcd->ab", sim.output("hand"), W)


def settle(sim):
    sim.run(100)  # the peaks form with the gate closed


def test_weights_converge_to_outer_product_inside_gated_region_and_stay_outside():
    sim = coupled()
    rng = np.random.default_rng(1)
    W0 = rng.uniform(0.0, 0.3, PRE + POST)
    sim.set_weights("map", W0)
    settle(sim)
    assert np.array_equal(sim.weights("map"), W0.astype(np.float32))  # gate closed: nothing moved
    sim.set_input("c_learn", 1.0)
    sim.run(3000)
    f_pre, f_post = sim.output("gaze").copy(), sim.output("hand").copy()
    target = np.multiply.outer(f_pre, f_post)
    inside = np.multiply.outer(f_pre > 0.01, f_post > 0.01)
    W = sim.weights("map")
    # Where the rate c f(u) f(v) / tau_l exceeds 0.3 / s, 30 s shrink the initial difference (< 0.3) below 1e-3.
    strong = inside & (target > 0.15)
    assert strong.sum() > 4
    assert np.max(np.abs(W[strong] - target[strong])) < 1e-3
    assert np.array_equal(W[~inside], W0.astype(np.float32)[~inside])


def test_no_learning_when_gate_is_zero():
    sim = coupled()
    W0 = np.full(PRE + POST, 0.2)
    sim.set_weights("map", W0)
    sim.run(500)
    assert np.array_equal(sim.weights("map"), W0.astype(np.float32))
    assert sim.learning_rate("map") == 0.0


def test_learning_rate_falls_as_learning_saturates():
    sim = coupled()
    settle(sim)
    sim.set_input("c_learn", 1.0)
    sim.step()
    early = sim.learning_rate("map")
    sim.run(2000)
    assert early > 0
    assert sim.learning_rate("map") < 0.05 * early


@pytest.mark.parametrize("readout", ["post", "pre"])
def test_readout_is_the_weighted_sum_of_the_other_fields_output(readout):
    sim = coupled(readout=readout)
    W = np.random.default_rng(2).random(PRE + POST)
    sim.set_weights("map", W)
    settle(sim)
    sim.step()
    assert np.allclose(sim.output("map"), _full_readout(sim, W, readout), rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("readout", ["post", "pre"])
def test_readout_stays_the_weighted_sum_while_learning_moves_the_peaks(readout):
    """The read-out skips the rows where the source field rests (it keeps the weights' sums instead): it must equal
    the full weighted sum after learning changed the weights and the peaks moved, and after a write into the view."""
    sim = coupled(readout=readout)
    sim.set_weights("map", np.random.default_rng(4).uniform(0.0, 0.5, PRE + POST))
    settle(sim)
    sim.set_input("c_learn", 1.0)
    for centre in ((2.0, 2.0), (6.0, 5.0), (4.0, 1.0)):
        sim.set_gauss("gaze_in", center=centre)
        sim.set_gauss("hand_in", center=(centre[1], centre[0] / 2))
        sim.run(60)
        got = sim.output("map").copy()  # computed by the step, before the weights are read back
        expect = _full_readout(sim, sim.weights("map").astype(float), readout)
        assert np.allclose(got, expect, rtol=1e-5, atol=1e-5), np.abs(got - expect).max()
    sim.weights("map")[...] = 0.25  # written through the view
    sim.step()
    expect = _full_readout(sim, sim.weights("map").astype(float), readout)
    assert np.allclose(sim.output("map"), expect, rtol=1e-5, atol=1e-5)


@pytest.mark.parametrize("floor", [0.0, 0.01])
def test_a_gate_at_rest_learns_only_without_a_floor(floor):
    """A gate node at rest outputs ~0.001: with a floor above that nothing is learned, without one W creeps."""
    sim = coupled(gate_floor=floor)
    settle(sim)
    sim.set_input("c_learn", 0.001)
    before = sim.weights("map").copy()
    sim.run(500)
    moved = float(np.abs(sim.weights("map") - before).max())
    if floor:
        assert moved == 0.0 and sim.learning_rate("map") == 0.0
    else:
        assert moved > 1e-3
    sim.set_input("c_learn", 1.0)  # above the floor it learns as ever
    sim.run(50)
    assert float(np.abs(sim.weights("map") - before).max()) > 0.1


def test_a_read_out_whose_connection_is_gated_off_is_not_computed(monkeypatch):
    """The read-out's only use is a connection whose gate rests below its floor: it is never computed and the target
    gets nothing; with the gate open it is computed once a step and drives the target."""
    import brain.dnf.simulator as simulator

    calls = []
    readout = simulator._CouplingRT.readout
    monkeypatch.setattr(simulator._CouplingRT, "readout", lambda self: (calls.append(1), readout(self))[1])
    arch = two_fields()
    arch.add(ExternalInput("use", ()))
    arch.add(HebbianCoupling("map", "gaze", "hand", tau_learn=0.5, gate="c_learn"))
    arch.add(Field("target", POST, h=0.0, tau=0.02))
    arch.connect("map", "target", 2.0, gate="use", gate_floor=0.01)
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.set_weights("map", np.random.default_rng(5).uniform(0.0, 0.5, PRE + POST))
    sim.set_input("use", 0.005)  # a node's resting tail
    calls.clear()
    sim.run(50)
    assert calls == [] and np.all(sim.activation("target") == 0.0)
    sim.set_input("use", 1.0)
    sim.run(100)
    assert len(calls) == 100
    expect = 2.0 * _full_readout(sim, sim.weights("map").astype(float), "post")
    assert np.allclose(sim.activation("target"), expect, rtol=1e-4, atol=1e-4)
    assert np.abs(expect).max() > 1.0


def test_a_map_read_out_used_as_a_gate_follows_the_current_outputs():
    """A map from a field onto a node reads out a scalar, which may gate a connection: the gate must be that read-out
    of every step, computed when the gate is read, not the value of whenever the read-out was last asked for."""
    arch = Architecture()
    arch.add(Field("pre", (10,), h=-3.0))
    arch.add(GaussInput("pre_in", (10,), amplitude=6.0, center=(3.0,), sigma=1.5))
    arch.connect("pre_in", "pre")
    arch.add(ExternalInput("one", ()))
    arch.add(Node("post", h=-3.0))
    arch.add(Node("tgt", h=-3.0, tau=0.02))
    arch.add(HebbianCoupling("m", "pre", "post", tau_learn=0.5, gate="one", gate_floor=0.5))  # learns while one = 1
    arch.connect("one", "tgt", 1.0, gate="m")
    sim = Simulator(arch.build(dt=0.01), seed=0)
    sim.set_weights("m", np.full((10,), 0.5))
    sim.set_input("one", 1.0)
    for _ in range(50):  # the map learns (the gate moves) and the target follows it
        sim.step()
    gate = float(np.dot(sim.output("pre"), sim.weights("m").astype(float)))
    assert abs(gate) > 0.05  # a gate that matters
    # tgt relaxes fast (tau 20 ms) towards h + 1.0 * gate: the gate it saw is the read-out of the last steps
    assert float(sim.activation("tgt")) == pytest.approx(-3.0 + gate, abs=0.02)


def test_writes_through_the_weights_view_show_in_every_later_read_out():
    """W = sim.weights(...) is writable: a write after the read-out was already asked for this step must still show in
    it (the read-out keeps the weights' sums, so it has to know)."""
    sim = coupled()
    sim.set_weights("map", np.random.default_rng(4).uniform(0.0, 0.5, PRE + POST))
    settle(sim)
    W = sim.weights("map")
    sim.output("map")  # read out before the write
    W[...] = 0.25
    expect = _full_readout(sim, W.astype(float), "post")
    assert np.allclose(sim.output("map"), expect, rtol=1e-5, atol=1e-5)
    sim.step()
    assert np.allclose(sim.output("map"), _full_readout(sim, W.astype(float), "post"), rtol=1e-5, atol=1e-5)
