"""One simulator steps a :class:`~brain.dnf.architecture.Network` with explicit Euler (Euler-Maruyama for noise).

Step order (fixed, and independent of declaration order because all inputs read the outputs of the same instant t):

1. inputs: for every field and node, lateral interaction + global inhibition + every incoming connection, all
   computed from the outputs at t;
2. integration: u += dt / tau (-u + h + input) + q sqrt(dt) / tau * xi, with xi drawn in declaration order;
3. learning: memory traces and Hebbian weights move with the outputs at t (and the gates' outputs at t);
4. time advances to t + dt, and the outputs are refreshed: f(u) of every field and node. A Hebbian read-out is
   computed from those when it is first used (by a connection whose gate is open, or by ``output()``), so a read-out
   nobody uses costs nothing. Between steps, ``output()`` always belongs to the current ``activation()``.

All buffers are allocated when the simulator is made; a step writes into them (only the small index sets of the
gated Hebbian block are allocated per learning step). Nodes are integrated together as one vector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from brain.dnf.architecture import Network
from brain.dnf.convolution import make_convolver
from brain.dnf.elements import (
    PRECISIONS,
    Connection,
    ExternalInput,
    Field,
    GaussInput,
    HebbianCoupling,
    MemoryTrace,
    Node,
)


class InputError(ValueError):
    """A value written into the network that does not fit (wrong shape, NaN, unknown element)."""


def gauss_pattern(shape, amplitude, center, sigma, borders) -> np.ndarray:
    """a exp(-1/2 sum_k ((x_k - c_k) / s_k)^2), with the shortest distance on cyclic dimensions (built as the outer
    product of one 1-D Gaussian per dimension: n_1 + ... + n_d exponentials instead of n_1 ... n_d)."""
    sig = (sigma,) * len(shape) if isinstance(sigma, int | float) else tuple(sigma)
    if amplitude == 0 or not shape:
        return np.full(shape, float(amplitude))
    total = None
    for n, c, s, b in zip(shape, center, sig, borders, strict=True):
        d = np.arange(n) - c
        if b == "cyclic":
            d = (d + n / 2) % n - n / 2
        g = np.exp(-0.5 * (d / s) ** 2)
        # a g_0[i] first, then times g_1[j], ...: the same products, in the same order, as scaling a filled array
        # dimension by dimension, without its field-sized passes.
        total = float(amplitude) * g if total is None else np.multiply.outer(total, g)
    return total


def euler_step(u, acc, h, rate, noise, noise_scale, rng: np.random.Generator) -> None:
    """u += dt/tau (-u + h + acc) + q sqrt(dt)/tau xi, in place (``acc`` is overwritten; rate = dt/tau)."""
    np.subtract(acc, u, out=acc)
    np.add(acc, h, out=acc)
    np.multiply(acc, rate, out=acc)
    np.add(u, acc, out=u)
    if noise is not None:
        rng.standard_normal(out=noise)
        np.multiply(noise, noise_scale, out=noise)
        np.add(u, noise, out=u)


class _FieldRT:
    """Run-time buffers of one field."""

    def __init__(self, spec: Field, dt: float):
        self.spec = spec
        dtype = PRECISIONS[spec.precision]
        self.u = np.full(spec.shape, spec.h, dtype=dtype)
        self.out = np.empty(spec.shape, dtype)
        self.scratch = np.empty(spec.shape, dtype)
        self.acc = np.empty(spec.shape, dtype)
        self.noise = np.empty(spec.shape, dtype) if spec.noise > 0 else None
        self.rate = dt / spec.tau
        self.noise_scale = spec.noise * math.sqrt(dt) / spec.tau
        self.conv = (
            make_convolver(spec.shape, spec.kernel, spec.border_list(), spec.convolution, dtype)
            if spec.kernel
            else None
        )
        if hasattr(self.conv, "in_view"):  # FFT: the output lives in the transform's input, the sum in its output
            self.out, self.acc = self.conv.in_view, self.conv.out_view
        self.incoming: list[_ConnectionRT] = []

    def integrate(self, rng: np.random.Generator) -> None:
        acc, out = self.acc, self.out
        if self.conv is not None:
            self.conv(out, acc)
        else:
            acc.fill(0.0)
        for conn in self.incoming:
            conn.add_into(acc)
        offset = self.spec.h
        if self.spec.global_inhibition:
            offset += self.spec.global_inhibition * float(out.sum())
        euler_step(self.u, acc, offset, self.rate, self.noise, self.noise_scale, rng)


class _NodesRT:
    """All nodes of a network as one vector (each node's u and output are 0-D views into it)."""

    def __init__(self, specs: list[Node], dt: float):
        self.specs = specs
        self.index = {s.name: i for i, s in enumerate(specs)}
        n = len(specs)
        self.h = np.array([s.h for s in specs], dtype=float)
        self.u = self.h.copy()
        self.out = np.empty(n)
        self.scratch = np.empty(n)
        self.acc = np.empty(n)
        self.c_exc = np.array([s.self_excitation for s in specs], dtype=float)
        self.rate = np.array([dt / s.tau for s in specs])
        self.noise_scale = np.array([s.noise * math.sqrt(dt) / s.tau for s in specs])
        self.noise = np.empty(n) if np.any(self.noise_scale > 0) else None
        # Nodes that share a sigmoid are squashed together.
        groups: dict = {}
        for i, s in enumerate(specs):
            groups.setdefault(s.sigmoid, []).append(i)
        self.groups = [(sig, np.array(ix)) for sig, ix in groups.items()]
        self.incoming: list[_ConnectionRT] = []

    def view_u(self, name: str) -> np.ndarray:
        return self.u[self.index[name], ...]

    def view_out(self, name: str) -> np.ndarray:
        return self.out[self.index[name], ...]

    def view_acc(self, name: str) -> np.ndarray:
        return self.acc[self.index[name], ...]

    def outputs(self) -> None:
        if len(self.groups) == 1:
            self.groups[0][0].apply(self.u, self.out, self.scratch)
            return
        for sig, ix in self.groups:
            self.out[ix] = sig.apply(self.u[ix], np.empty(len(ix)), np.empty(len(ix)))

    def plan(self) -> None:
        """Group the incoming connections for :meth:`integrate` (after all of them are appended).

        Most of them carry one node's output to another node, ungated: ~65 per step in the whole architecture,
        each a few numpy calls on 0-D views. They are applied in layers, layer k holding every target's k-th
        incoming connection, so that each layer's plain node-to-node connections are one gather, one product and
        one scattered sum; every target still sums its inputs in its own declaration order, so the result is the
        same to the last bit as one connection at a time."""
        rank: dict[int, int] = {}
        layers: list[tuple[list, list]] = []
        for conn in self.incoming:
            t = self.index[conn.spec.target]
            k = rank.get(t, 0)
            rank[t] = k + 1
            if k == len(layers):
                layers.append(([], []))
            plain = (
                conn.spec.source in self.index
                and conn.gate_out is None
                and conn.pattern is None
                and conn.conv is None
                and conn.contraction is None
            )
            if plain:
                layers[k][0].append((t, self.index[conn.spec.source], conn.weight))
            else:
                layers[k][1].append(conn)
        self._layers = []
        for plain, other in layers:
            if plain:
                t, src, w = (np.array(v) for v in zip(*plain, strict=True))
                self._layers.append((t, src, w.astype(float), np.empty(len(t)), other))
            else:
                self._layers.append((None, None, None, None, other))

    def integrate(self, rng: np.random.Generator) -> None:
        acc, out = self.acc, self.out
        np.multiply(self.c_exc, out, out=acc)
        for t, src, w, buf, other in self._layers:
            if t is not None:
                np.multiply(w, out[src], out=buf)
                acc[t] += buf
            for conn in other:
                conn.add_into(conn.target_acc)
        euler_step(self.u, acc, self.h, self.rate, self.noise, self.noise_scale, rng)


class _Contraction:
    """Sum or max of a source output over some axes, computed at most once per step for every connection using it."""

    def __init__(self, source_out: np.ndarray, axes: tuple[int, ...], how: str):
        self.src = source_out
        self.axes = axes
        self.fn = np.sum if how == "sum" else np.max
        self.buf = np.empty([n for i, n in enumerate(source_out.shape) if i not in axes], source_out.dtype)
        self.stamp = -1
        # A sum over the leading or the trailing dimensions of a contiguous output is one BLAS matrix-vector product
        # with a vector of ones (a field over hue summed to image space: ~10x faster than numpy's reduction over a
        # short contiguous axis).
        self._gemv = None
        # A max over the trailing dimensions likewise: the output transposed into a buffer, then reduced along its
        # leading axis, whose rows are contiguous (a field over hue to image space: ~3x faster, the same values).
        self._columns = None
        nd, shape = source_out.ndim, source_out.shape
        trailing = nd > 0 and axes == tuple(range(nd - len(axes), nd))
        if how == "sum" and nd > 0 and source_out.flags.c_contiguous:
            n = math.prod(shape[i] for i in axes)
            ones = np.ones(n, source_out.dtype)
            if trailing:
                self._gemv = (source_out.reshape(-1, n), ones)
            elif axes == tuple(range(len(axes))):
                self._gemv = (ones, source_out.reshape(n, -1))
        elif how == "max" and trailing and len(axes) < nd and source_out.flags.c_contiguous:
            n = math.prod(shape[i] for i in axes)
            rows = source_out.reshape(-1, n)
            self._columns = (rows.T, np.empty((n, rows.shape[0]), source_out.dtype))

    def compute(self, stamp: int) -> np.ndarray:
        if stamp != self.stamp:
            if self._gemv is not None:
                np.matmul(*self._gemv, out=self.buf.reshape(-1))
            elif self._columns is not None:
                view, cols = self._columns
                np.copyto(cols, view)
                np.maximum.reduce(cols, axis=0, out=self.buf.reshape(-1))
            else:
                self.fn(self.src, axis=self.axes, out=self.buf)
            self.stamp = stamp
        return self.buf


class _ConnectionRT:
    """A compiled connection: contraction (shared), permutation and expansion planned once, buffers preallocated."""

    def __init__(
        self,
        spec: Connection,
        source_out: np.ndarray,
        target_acc: np.ndarray,
        gate_out,
        tgt_shape,
        contractions: dict,
        clock: list[int],
        pattern: np.ndarray | None = None,
        tgt_borders: tuple[str, ...] | None = None,
    ):
        self.spec = spec
        self.pattern = pattern
        self.raw = source_out
        if pattern is not None:  # the weighted source lives in a buffer of its own, refreshed before each use
            source_out = np.empty(source_out.shape, source_out.dtype)
        self.src = source_out
        self.target_acc = target_acc
        self.gate_out = gate_out
        self.gate_floor = float(spec.gate_floor)
        self.weight = float(spec.weight)
        self.clock = clock  # the simulator's step counter, boxed: contractions are cached per step
        self.contraction = None
        self.coupling: _CouplingRT | None = None  # a Hebbian read-out as source: computed when first used
        self.gate_coupling: _CouplingRT | None = None  # ... or as gate
        base = source_out
        if spec.projection is not None and source_out.ndim > 0:
            dims = spec.projection.dims
            axes = tuple(i for i, d in enumerate(dims) if d is None)
            kept = [d for d in dims if d is not None]
            if axes:
                # A weighted source is this connection's own: its contraction is not shared.
                key = (spec.source, id(self) if pattern is not None else None, axes, spec.projection.contraction)
                if key not in contractions:
                    contractions[key] = _Contraction(source_out, axes, spec.projection.contraction)
                self.contraction = contractions[key]
                base = self.contraction.buf
            perm = tuple(np.argsort(kept))
            missing = tuple(d for d in range(len(tgt_shape)) if d not in kept)
        else:
            perm, missing = (), ()
        self.scalar = source_out.ndim == 0 or base.ndim == 0
        self.raw_view = self._arrange(base, perm, missing)
        # The weighted source in the target's precision: the sum into the target is then of one type.
        self.wbuf = None if self.scalar else np.empty(base.shape, target_acc.dtype)
        self.view = None if self.scalar else self._arrange(self.wbuf, perm, missing)
        self.conv = None
        if spec.kernel is not None:
            # Smoothing in the target's space follows the target field's borders (a hue axis wraps around).
            self.conv = make_convolver(tgt_shape, spec.kernel, tgt_borders or ("zero",) * len(tgt_shape))
            self.smooth_in = np.empty(tgt_shape)
            self.smooth_out = np.empty(tgt_shape)

    @staticmethod
    def _arrange(base: np.ndarray, perm: tuple, missing: tuple) -> np.ndarray:
        view = base.transpose(perm) if len(perm) > 1 else base
        return np.expand_dims(view, missing) if missing else view

    def add_into(self, acc: np.ndarray) -> None:
        w = self.weight
        if self.gate_out is not None:
            if self.gate_coupling is not None:
                self.gate_coupling.ensure()
            g = float(self.gate_out)
            if self.gate_floor and g < self.gate_floor:
                return
            w *= g
            if w == 0.0:
                return
        if self.coupling is not None:
            self.coupling.ensure()
        if self.pattern is not None:
            np.multiply(self.raw, self.pattern, out=self.src)
        base = self.contraction.compute(self.clock[0]) if self.contraction is not None else self.src
        if self.scalar:
            value = w * float(base)
            if self.conv is None:
                np.add(acc, value, out=acc)
                return
            self.smooth_in.fill(value)
        elif self.conv is None and w == 1.0:
            np.add(acc, self.raw_view, out=acc)
            return
        else:
            np.multiply(base, w, out=self.wbuf)
            if self.conv is None:
                np.add(acc, self.view, out=acc)
                return
            np.copyto(self.smooth_in, self.view)
        self.conv(self.smooth_in, self.smooth_out)
        np.add(acc, self.smooth_out, out=acc)


class _TraceRT:
    def __init__(self, spec: MemoryTrace, source_out: np.ndarray, dt: float):
        self.spec = spec
        self.f = source_out
        self.p = np.zeros(source_out.shape)
        self.a = np.empty(source_out.shape)
        self.b = np.empty(source_out.shape)
        self.k_build = dt / spec.tau_build
        self.k_decay = dt / spec.tau_decay

    def learn(self) -> None:
        """P += dt [ (f - P) f / tau_build - P (1 - f) / tau_decay ]."""
        f, p, a, b = self.f, self.p, self.a, self.b
        np.subtract(f, p, out=a)
        np.multiply(a, f, out=a)
        np.multiply(a, self.k_build, out=a)
        np.subtract(1.0, f, out=b)
        np.multiply(b, p, out=b)
        np.multiply(b, self.k_decay, out=b)
        np.subtract(a, b, out=a)
        np.add(p, a, out=p)


class _CouplingRT:
    """A Hebbian coupling at run time. W is float32, rows = source cells of the read-out, columns = its targets.

    The read-out I = sum_x W(x, :) f(x) is computed as c S + sum_x (f(x) - c) W(x, :), with c = min f and the
    column sums S = sum_x W(x, :): a field at rest outputs nearly the same small f(h) almost everywhere (a logistic
    sigmoid is not zero there), so only the rows between the first and the last cell that exceed c by more than
    ``SPAN_EPS`` (one contiguous block around the peaks) enter the product. The skipped rows change I by less than
    SPAN_EPS sum_x |W(x, :)|."""

    SPAN_EPS = 1e-6

    def __init__(self, spec: HebbianCoupling, pre_out, post_out, gate_out, dt: float):
        self.spec = spec
        self.pre = pre_out
        self.post = post_out
        self.gate_out = gate_out
        self.k = dt / spec.tau_learn
        self.dt = dt
        self.rate = 0.0  # max |dW/dt| of the last learning step: how far learning is from saturation
        if spec.readout == "post":
            n, self.out = pre_out.size, np.empty(post_out.shape)
            self.W = np.zeros((pre_out.size, post_out.size), dtype=np.float32)
        else:  # stored transposed, so that the read-out's rows are contiguous either way
            n, self.out = post_out.size, np.empty(pre_out.shape)
            self.W = np.zeros((post_out.size, pre_out.size), dtype=np.float32)
        self.diff = np.empty(n)
        self.diff32 = np.empty(n, dtype=np.float32)
        self.active = np.empty(n, dtype=bool)
        self.dst32 = np.empty(self.W.shape[1], dtype=np.float32)
        self.S = np.zeros(self.W.shape[1])  # column sums of W (float64), kept up to date by every write
        self.S_stale = False
        self.fresh = False  # ``out`` holds the read-out of the current outputs and weights
        self.exposed = False  # a writable view of W is out (Simulator.weights) until the next step's end
        self.gate_coupling: _CouplingRT | None = None  # the gate, when it is another coupling's read-out

    def weights_changed(self) -> None:
        """W was written from outside (loaded, restored): recompute its sums before the next use."""
        self.S_stale = True
        self.fresh = False

    def expose(self) -> None:
        """A writable view of W is handed out: until the step ends, every read-out takes W as it is then."""
        self.exposed = True

    def outputs_refreshed(self) -> None:
        """The outputs moved on (a step ended): read out again when first used; a view handed out during the step may
        have been written, so its sums are recomputed once more."""
        self.fresh = False
        if self.exposed:
            self.S_stale = True
            self.exposed = False

    def ensure(self) -> np.ndarray:
        """The read-out of the current outputs and weights, computed on first use after they changed. A read-out
        whose every use is a gated connection at rest is never computed (the 4-D map: ~0.2 ms a step)."""
        if self.exposed:  # W may have been written through the view since the last read-out: sums and all again
            self.S_stale = True
            self.fresh = False
        if not self.fresh:
            self.readout()
            self.fresh = True
        return self.out

    def readout(self) -> None:
        """I(y) = sum_x W(x, y) f(u(x)) (or the transpose)."""
        if self.S_stale:
            self.W.sum(axis=0, dtype=np.float64, out=self.S)
            self.S_stale = False
        src = (self.pre if self.spec.readout == "post" else self.post).reshape(-1)
        c = float(src.min())
        np.subtract(src, c, out=self.diff)
        flat = self.out.reshape(-1)
        np.multiply(self.S, c, out=flat)
        active = np.greater(self.diff, self.SPAN_EPS, out=self.active)
        i0 = int(active.argmax())
        if active[i0]:
            i1 = active.size - int(active[::-1].argmax())
            np.copyto(self.diff32[i0:i1], self.diff[i0:i1])
            np.matmul(self.diff32[i0:i1], self.W[i0:i1], out=self.dst32)
            flat += self.dst32

    def gate(self) -> float:
        if self.spec.gate is None:
            return self.spec.gate_gain
        if self.gate_coupling is not None:
            self.gate_coupling.ensure()
        g = float(self.gate_out)
        return 0.0 if g < self.spec.gate_floor else self.spec.gate_gain * g

    def learn(self) -> None:
        """Eq. (2) on the block where both outputs exceed the threshold."""
        c = self.gate()
        self.rate = 0.0
        if c <= 0.0:
            return
        pre, post = self.pre.reshape(-1), self.post.reshape(-1)
        ia = np.flatnonzero(pre > self.spec.threshold)
        ib = np.flatnonzero(post > self.spec.threshold)
        if ia.size == 0 or ib.size == 0:
            return
        P = np.multiply.outer(pre[ia], post[ib])
        rows, cols = (ia, ib) if self.spec.readout == "post" else (ib, ia)
        if self.spec.readout != "post":
            P = P.T
        block = np.ix_(rows, cols)
        W = self.W[block].astype(float)
        dW = (self.k * c) * P * (P - W)
        new = (W + dW).astype(np.float32)
        self.W[block] = new
        self.S[cols] += (new - W).sum(axis=0)  # as stored (float32-rounded), so S stays the sum of W
        self.rate = float(np.abs(dW).max()) / self.dt


@dataclass
class Snapshot:
    """The whole mutable state of a simulator (arrays copied)."""

    time: float
    steps: int
    arrays: dict[str, np.ndarray]
    gauss: dict[str, tuple]
    rng: dict


class Simulator:
    """Steps a network: ``sim = Simulator(net, seed); sim.step(); sim.output("field")``."""

    def __init__(self, network: Network, seed: int | None = 0):
        self.network = network
        self.dt = network.dt
        self.seed = seed
        self.rng = np.random.Generator(np.random.PCG64(seed))
        self.time = 0.0
        self.steps = 0
        els = network.elements
        self._fields: dict[str, _FieldRT] = {n: _FieldRT(e, self.dt) for n, e in els.items() if isinstance(e, Field)}
        self._nodes = _NodesRT([e for e in els.values() if isinstance(e, Node)], self.dt)
        self._inputs: dict[str, np.ndarray] = {}
        self._gauss: dict[str, tuple] = {}
        for n, e in els.items():
            if isinstance(e, ExternalInput):
                self._inputs[n] = np.full(e.shape, e.initial, dtype=PRECISIONS[e.precision])
            elif isinstance(e, GaussInput):
                self._gauss[n] = (e.amplitude, tuple(e.center), e.sigma)
                self._inputs[n] = gauss_pattern(e.shape, e.amplitude, e.center, e.sigma, e.border_list())
        self._traces = {
            n: _TraceRT(e, self.output(e.source), self.dt) for n, e in els.items() if isinstance(e, MemoryTrace)
        }
        self._couplings: dict[str, _CouplingRT] = {}
        hebbian = {n for n, e in els.items() if isinstance(e, HebbianCoupling)}
        for n, e in els.items():
            if isinstance(e, HebbianCoupling):
                gate = self.output(e.gate) if e.gate and e.gate not in hebbian else None
                self._couplings[n] = _CouplingRT(e, self.output(e.pre), self.output(e.post), gate, self.dt)
        for c in self._couplings.values():
            if c.spec.gate in hebbian:  # gated by another map's (0-D) read-out, whatever the declaration order
                c.gate_coupling = self._couplings[c.spec.gate]
                c.gate_out = c.gate_coupling.out
        self._clock = [0]
        contractions: dict = {}
        for spec in network.connections:
            gate = self.output(spec.gate) if spec.gate else None
            borders = None
            if spec.target in self._fields:
                rt = self._fields[spec.target]
                acc = rt.acc
                borders = rt.spec.border_list()
            else:
                rt = self._nodes
                acc = self._nodes.view_acc(spec.target)
            pattern = self.output(spec.pattern) if spec.pattern else None
            coupling = self._couplings.get(spec.source)
            source = coupling.out if coupling is not None else self.output(spec.source)  # not read out yet
            conn = _ConnectionRT(
                spec, source, acc, gate, network.shape_of(spec.target), contractions, self._clock, pattern, borders
            )
            conn.coupling = coupling
            conn.gate_coupling = self._couplings.get(spec.gate) if spec.gate else None
            rt.incoming.append(conn)
        self._nodes.plan()
        self._field_list = list(self._fields.values())
        self._coupling_list = list(self._couplings.values())
        self._trace_list = list(self._traces.values())
        self._refresh_outputs()

    # -- stepping -------------------------------------------------------------------------------------------------

    def _refresh_outputs(self) -> None:
        for f in self._field_list:
            f.spec.sigmoid.apply(f.u, f.out, f.scratch)
        if self._nodes.specs:
            self._nodes.outputs()
        for c in self._coupling_list:
            c.outputs_refreshed()  # read out when first used (_CouplingRT.ensure)

    def step(self) -> None:
        """Advance the network by one dt (the order is the module docstring's)."""
        rng = self.rng
        for f in self._field_list:
            f.integrate(rng)
        if self._nodes.specs:
            self._nodes.integrate(rng)
        for t in self._trace_list:
            t.learn()
        for c in self._coupling_list:
            c.learn()
        self.time += self.dt
        self.steps += 1
        self._clock[0] += 1
        self._refresh_outputs()

    def run(self, n: int) -> None:
        for _ in range(n):
            self.step()

    # -- reading --------------------------------------------------------------------------------------------------

    def _check_name(self, name: str) -> None:
        if name not in self.network.elements:
            raise InputError(f"unknown element '{name}'")

    def activation(self, name: str) -> np.ndarray:
        """u of a field or node (a read-only view)."""
        self._check_name(name)
        if name in self._fields:
            v = self._fields[name].u.view()
        elif name in self._nodes.index:
            v = self._nodes.view_u(name).view()
        else:
            raise InputError(f"element '{name}' has no activation (it is not a field or node)")
        v.flags.writeable = False
        return v

    def output(self, name: str) -> np.ndarray:
        """The output of an element: f(u) of fields and nodes, values of inputs, P of traces, a coupling's read-out.

        The array is the simulator's own buffer (updated in place every step); do not write to it.
        """
        self._check_name(name)
        if name in self._fields:
            return self._fields[name].out
        if name in self._nodes.index:
            return self._nodes.view_out(name)
        if name in self._inputs:
            return self._inputs[name]
        if name in getattr(self, "_traces", {}):
            return self._traces[name].p
        if name in getattr(self, "_couplings", {}):
            return self._couplings[name].ensure()
        raise InputError(f"element '{name}' is not built yet")

    def node(self, name: str) -> float:
        """f(u) of a node as a float (after the last step's outputs were refreshed)."""
        nodes = self._nodes
        i = nodes.index.get(name)
        return float(self.output(name)) if i is None else float(nodes.out[i])

    def weights(self, name: str) -> np.ndarray:
        """W of a Hebbian coupling, shaped pre.shape + post.shape (a view)."""
        if name not in self._couplings:
            raise InputError(f"element '{name}' is not a HebbianCoupling")
        c = self._couplings[name]
        c.expose()  # the caller may write into the view
        if c.spec.readout == "post":
            return c.W.reshape(c.pre.shape + c.post.shape)
        return c.W.T.reshape(c.pre.shape + c.post.shape)

    def learning_rate(self, name: str) -> float:
        """max |dW/dt| of a coupling's last learning step (0 when its gate was closed)."""
        return self._couplings[name].rate

    # -- writing --------------------------------------------------------------------------------------------------

    def set_input(self, name: str, values) -> None:
        """Write an ExternalInput (a scalar broadcasts); rejects wrong shapes and non-finite values."""
        self._check_name(name)
        if not isinstance(self.network.elements[name], ExternalInput):
            raise InputError(f"element '{name}' is not an ExternalInput")
        buf = self._inputs[name]
        if type(values) is float or type(values) is int or type(values) is bool:
            # The nodes' task and condition inputs, a dozen a step: the same value as through numpy, fewer calls.
            value = float(values)
            if not math.isfinite(value):
                raise InputError(f"input '{name}': values contain NaN or inf")
            buf.fill(value)
            return
        # A float array as it is (a float32 buffer takes it by the same rounding either way).
        plain = type(values) is np.ndarray and (values.dtype == np.float64 or values.dtype == np.float32)
        arr = values if plain else np.asarray(values, dtype=float)
        if arr.shape != buf.shape and arr.shape != ():
            raise InputError(f"input '{name}': expected shape {buf.shape}, got {arr.shape}")
        if not np.isfinite(arr).all():
            raise InputError(f"input '{name}': values contain NaN or inf")
        np.copyto(buf, arr)

    def set_gauss(self, name: str, *, amplitude=None, center=None, sigma=None) -> None:
        """Change a GaussInput's amplitude, centre [cells] or width [cells]."""
        self._check_name(name)
        spec = self.network.elements[name]
        if not isinstance(spec, GaussInput):
            raise InputError(f"element '{name}' is not a GaussInput")
        a, c, s = self._gauss[name]
        a = a if amplitude is None else float(amplitude)
        c = c if center is None else tuple(float(x) for x in center)
        s = s if sigma is None else sigma
        if len(c) != len(spec.shape) or not all(math.isfinite(x) for x in (a, *c)):
            raise InputError(f"input '{name}': center must have {len(spec.shape)} finite values, amplitude finite")
        if self._gauss[name] == (a, c, s):
            return  # unchanged (a head at rest, an input kept off): the pattern is already there
        self._gauss[name] = (a, c, s)
        np.copyto(self._inputs[name], gauss_pattern(spec.shape, a, c, s, spec.border_list()))

    def set_weights(self, name: str, W) -> None:
        """Load a coupling's weights (e.g. a learned map), shaped pre.shape + post.shape."""
        if name not in self._couplings:
            raise InputError(f"element '{name}' is not a HebbianCoupling")
        c = self._couplings[name]
        arr = np.asarray(W, dtype=np.float32)
        if arr.shape != c.pre.shape + c.post.shape:
            raise InputError(f"coupling '{name}': expected weights {c.pre.shape + c.post.shape}, got {arr.shape}")
        if not np.isfinite(arr).all():
            raise InputError(f"coupling '{name}': weights contain NaN or inf")
        if c.spec.readout == "post":
            np.copyto(c.W, arr.reshape(c.W.shape))
        else:
            np.copyto(c.W, arr.reshape(c.pre.size, c.post.size).T)
        c.weights_changed()

    # -- state ----------------------------------------------------------------------------------------------------

    def _arrays(self) -> dict[str, np.ndarray]:
        arrays = {f"u/{n}": f.u for n, f in self._fields.items()}
        arrays["u/<nodes>"] = self._nodes.u
        arrays.update({f"in/{n}": v for n, v in self._inputs.items()})
        arrays.update({f"trace/{n}": t.p for n, t in self._traces.items()})
        arrays.update({f"W/{n}": c.W for n, c in self._couplings.items()})
        return arrays

    def snapshot(self) -> Snapshot:
        """A copy of the whole state: activations, inputs, traces, weights, noise generator, time."""
        return Snapshot(
            time=self.time,
            steps=self.steps,
            arrays={k: v.copy() for k, v in self._arrays().items()},
            gauss=dict(self._gauss),
            rng=self.rng.bit_generator.state,
        )

    def restore(self, snap: Snapshot) -> None:
        """Put a snapshot back (into the existing buffers, so views handed out stay valid)."""
        arrays = self._arrays()
        if set(arrays) != set(snap.arrays):
            raise InputError("snapshot does not belong to this network")
        for k, v in arrays.items():
            np.copyto(v, snap.arrays[k])
        self._gauss = dict(snap.gauss)
        self.rng.bit_generator.state = snap.rng
        self.time, self.steps = snap.time, snap.steps
        for c in self._couplings.values():
            c.weights_changed()
        self._refresh_outputs()

    def reset(self) -> None:
        """Back to resting levels, zero traces and inputs at their declared values; learned weights are kept."""
        for f in self._field_list:
            f.u.fill(f.spec.h)
        np.copyto(self._nodes.u, self._nodes.h)
        for t in self._trace_list:
            t.p.fill(0.0)
        self.time, self.steps = 0.0, 0
        self._refresh_outputs()
