"""The named elements an architecture is declared from, and the connections between them.

These are frozen descriptions (parameters only); the mutable state lives in :class:`brain.dnf.simulator.Simulator`.
Time constants are in seconds, sizes in cells, activations in the units of Eq. (1).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from brain.dnf.kernels import Kernel
from brain.dnf.sigmoids import AbsSigmoid, Sigmoid

Shape = tuple[int, ...]


#: A field's or an input's ``precision`` and the array type it stores its values in.
PRECISIONS = {"double": np.float64, "single": np.float32}


@dataclass(frozen=True)
class Field:
    """A Dynamic Neural Field of 1 to 4 dimensions integrating Eq. (1):

    tau du/dt = -u + h + (w * f(u)) + g_glob sum f(u) + sum_i c_i I_i + q xi(t)

    ``kernel`` is w (None: no lateral interaction), ``global_inhibition`` is g_glob (<= 0 for inhibition), ``noise``
    is q (Euler-Maruyama: the increment is q sqrt(dt) / tau times a standard normal), ``borders`` is "zero" or
    "cyclic", per dimension or for all, ``convolution`` is "auto", "direct" or "fft". ``precision`` "single" keeps
    the field's activation, output and convolution in float32 (as cedar's fields are): half the memory traffic and
    twice the BLAS speed for a large field, about 1e-7 relative rounding per step.
    """

    name: str
    shape: Shape
    tau: float = 0.1
    h: float = -5.0
    sigmoid: Sigmoid = field(default_factory=AbsSigmoid)
    kernel: Kernel | None = None
    global_inhibition: float = 0.0
    noise: float = 0.0
    borders: str | tuple[str, ...] = "zero"
    convolution: str = "auto"
    precision: str = "double"

    def border_list(self) -> tuple[str, ...]:
        return (self.borders,) * len(self.shape) if isinstance(self.borders, str) else tuple(self.borders)


@dataclass(frozen=True)
class Node:
    """A dynamic node (a 0-D field): tau du/dt = -u + h + c_exc f(u) + sum_i c_i I_i + q xi(t)."""

    name: str
    tau: float = 0.1
    h: float = -5.0
    self_excitation: float = 0.0
    sigmoid: Sigmoid = field(default_factory=AbsSigmoid)
    noise: float = 0.0

    @property
    def shape(self) -> Shape:
        return ()


@dataclass(frozen=True)
class GaussInput:
    """A localised stimulus a exp(-1/2 sum_k ((x_k - c_k) / sigma_k)^2) (peak amplitude a, centre in cells).

    Amplitude, centre and width can be changed while running (:meth:`Simulator.set_gauss`).
    """

    name: str
    shape: Shape
    amplitude: float
    center: tuple[float, ...]
    sigma: float | tuple[float, ...] = 3.0
    borders: str | tuple[str, ...] = "zero"

    def border_list(self) -> tuple[str, ...]:
        return (self.borders,) * len(self.shape) if isinstance(self.borders, str) else tuple(self.borders)


@dataclass(frozen=True)
class ExternalInput:
    """Values written from outside each step (camera images, proprioception, task signals, boosts); ``precision``
    "single" stores them as float32 (for an input that feeds a single-precision field)."""

    name: str
    shape: Shape = ()
    initial: float = 0.0
    precision: str = "double"


@dataclass(frozen=True)
class MemoryTrace:
    """A memory trace (cedar's "preshape") P of a field's output f = f(u(x)):

    dP/dt = (1 / tau_build) (-P + f) f - (1 / tau_decay) P (1 - f)

    It builds up towards f where the field is active and decays where it is not. Its output is P.
    """

    name: str
    source: str
    tau_build: float = 1.0
    tau_decay: float = 10.0


@dataclass(frozen=True)
class HebbianCoupling:
    """An adaptive coupling W(x, y) between the outputs of ``pre`` (x) and ``post`` (y), learned by Eq. (2):

    tau_l dW/dt = c_learn (f(u) (x) f(v)) (-W + f(u) (x) f(v)),  c_learn = gate_gain * output(gate)

    The update runs where f(u) and f(v) both exceed ``threshold`` (sigmoid outputs are never exactly zero, so this
    makes Eq. (2)'s "where the product is positive" concrete); elsewhere W is left as it is. The element's output is
    the read-out into ``post``'s space, I(y) = sum_x W(x, y) f(u(x)), or with ``readout="pre"`` the transposed
    read-out into ``pre``'s space. Weights are float32, as in cedar: the 4-D maps are large and memory-bound.
    ``gate_floor``: while the gate's output is below it, nothing is learned. A gate node at rest still outputs its
    sigmoid's tail (~0.001); without a floor the map would go on learning, at that rate, whatever gaze and hand
    happen to be together outside the learning windows (a time constant of tau_learn / 0.001, ~100 s for 0.1 s).
    """

    name: str
    pre: str
    post: str
    tau_learn: float = 1.0
    gate: str | None = None
    gate_gain: float = 1.0
    threshold: float = 0.01
    readout: str = "post"
    gate_floor: float = 0.0


@dataclass(frozen=True)
class Projection:
    """Maps a source output onto a target space of another dimensionality.

    ``dims[i]`` is the target dimension that source dimension i becomes, or None to contract it away
    (``contraction`` "sum" or "max"); target dimensions no source dimension maps to are expanded (the input is
    constant along them). ``Projection(dims=())`` from a node expands its value over the whole target.
    """

    dims: tuple[int | None, ...]
    contraction: str = "sum"


@dataclass(frozen=True)
class Connection:
    """An input c_i I_i of Eq. (1): ``weight`` times the (projected, optionally smoothed) output of ``source``.

    ``kernel`` smooths the input in the target's space, with the target field's borders (a cyclic hue axis wraps).
    ``gate`` names a 0-D element whose output multiplies the connection (an intention node switching a coupling on).
    ``pattern`` names a GaussInput or ExternalInput of the source's shape whose values weight the source cell by
    cell before the projection (a synaptic weight pattern, e.g. "what is at the fovea").
    ``gate_floor``: a gate output below it counts as 0 and the coupling is skipped (a node at rest still outputs its
    sigmoid's tail, ~0.001: for a large source that is a full multiply every step for next to no input).
    """

    source: str
    target: str
    weight: float = 1.0
    projection: Projection | None = None
    kernel: Kernel | None = None
    gate: str | None = None
    pattern: str | None = None
    gate_floor: float = 0.0


Element = Field | Node | GaussInput | ExternalInput | MemoryTrace | HebbianCoupling
