"""Declaring an architecture: named elements and connections, validated into an immutable :class:`Network`.

The paper's modules are builder functions that add elements and connections to one :class:`Architecture`;
:meth:`Architecture.build` checks every parameter and shape and names the element at fault.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

from brain.dnf.elements import (
    PRECISIONS,
    Connection,
    Element,
    ExternalInput,
    Field,
    GaussInput,
    HebbianCoupling,
    MemoryTrace,
    Node,
    Projection,
    Shape,
)
from brain.dnf.kernels import BORDERS
from brain.dnf.sigmoids import validate_sigmoid

DYNAMIC = (Field, Node)


def _check_gate_floor(where: str, floor: float, gate: str | None) -> None:
    """A gate floor (of a connection or a Hebbian coupling) is in [0, 1) and needs a gate."""
    if not (_finite(floor) and 0.0 <= floor < 1.0):
        raise ArchitectureError(f"{where}: gate_floor must be in [0, 1), got {floor}")
    if floor and gate is None:
        raise ArchitectureError(f"{where}: gate_floor needs a gate")


class ArchitectureError(ValueError):
    """An architecture that cannot be simulated; the message names the element and the parameter."""


def output_shape(elements: dict[str, Element], name: str) -> Shape:
    """Shape of an element's output: traces have their source's, couplings the shape of the space they read into."""
    el = elements[name]
    if isinstance(el, MemoryTrace):
        return output_shape(elements, el.source)
    if isinstance(el, HebbianCoupling):
        return output_shape(elements, el.post if el.readout == "post" else el.pre)
    return tuple(el.shape)


def _finite(x: float) -> bool:
    return isinstance(x, int | float) and math.isfinite(x)


def check_tau(where: str, param: str, tau: float, dt: float) -> None:
    """A time constant an Euler step of ``dt`` can integrate: positive, finite and larger than ``dt`` (at dt >= tau
    the step overshoots the fixed point)."""
    if not (_finite(tau) and tau > 0):
        raise ArchitectureError(f"{where}: {param} must be positive, got {tau}")
    if dt >= tau:
        raise ArchitectureError(f"{where}: {param}={tau} must be larger than the step dt={dt} (Euler stability)")


class Architecture:
    """A mutable declaration: ``add`` elements, ``connect`` them, then ``build(dt)``."""

    def __init__(self) -> None:
        self.elements: dict[str, Element] = {}
        self.connections: list[Connection] = []

    def add(self, element: Element) -> Element:
        name = getattr(element, "name", None)
        if not isinstance(name, str) or not name:
            raise ArchitectureError(f"element {element!r}: name must be a non-empty string")
        if name in self.elements:
            raise ArchitectureError(f"element '{name}': name already used")
        self.elements[name] = element
        return element

    def connect(
        self,
        source: str,
        target: str,
        weight: float = 1.0,
        *,
        projection: Projection | None = None,
        kernel=None,
        gate: str | None = None,
        pattern: str | None = None,
        gate_floor: float = 0.0,
    ) -> Connection:
        conn = Connection(source, target, weight, projection, kernel, gate, pattern, gate_floor)
        self.connections.append(conn)
        return conn

    def shape_of(self, name: str) -> Shape:
        """Shape of an element's output."""
        return output_shape(self.elements, name)

    def build(self, dt: float) -> Network:
        """Validate everything against the step ``dt`` [s] and freeze the result."""
        if not (_finite(dt) and dt > 0):
            raise ArchitectureError(f"dt must be positive and finite, got {dt}")
        for el in self.elements.values():
            self._check_element(el, dt)
        for conn in self.connections:
            self._check_connection(conn)
        return Network(dict(self.elements), tuple(self.connections), float(dt))

    # -- checks ---------------------------------------------------------------------------------------------------

    def _need(self, name: str | None, where: str, what: str) -> Element:
        if name not in self.elements:
            known = ", ".join(sorted(self.elements)) or "none"
            raise ArchitectureError(f"{where}: {what} '{name}' is not an element of the architecture (known: {known})")
        return self.elements[name]

    def _need_scalar(self, name: str, where: str, what: str) -> None:
        self._need(name, where, what)
        if self.shape_of(name) != ():
            raise ArchitectureError(f"{where}: {what} '{name}' must be 0-D (a node), has shape {self.shape_of(name)}")

    def _check_element(self, el: Element, dt: float) -> None:
        where = f"element '{el.name}'"
        if isinstance(el, Field | GaussInput | ExternalInput):
            shape = el.shape
            if not isinstance(shape, tuple) or not all(isinstance(n, int) and n > 0 for n in shape):
                raise ArchitectureError(f"{where}: shape must be a tuple of positive ints, got {shape!r}")
            if isinstance(el, Field) and not 1 <= len(shape) <= 4:
                raise ArchitectureError(f"{where}: a Field has 1 to 4 dimensions (use Node for 0-D), got {shape}")
        if isinstance(el, DYNAMIC):
            check_tau(where, "tau", el.tau, dt)
            for param in ("h", "noise"):
                if not _finite(getattr(el, param)):
                    raise ArchitectureError(f"{where}: {param} must be finite, got {getattr(el, param)}")
            if el.noise < 0:
                raise ArchitectureError(f"{where}: noise must be >= 0, got {el.noise}")
            validate_sigmoid(el.sigmoid, where)
        if isinstance(el, Node) and not _finite(el.self_excitation):
            raise ArchitectureError(f"{where}: self_excitation must be finite, got {el.self_excitation}")
        if isinstance(el, Field):
            borders = el.border_list()
            if len(borders) != len(el.shape) or any(b not in BORDERS for b in borders):
                raise ArchitectureError(f"{where}: borders must be one of {BORDERS} per dimension, got {el.borders!r}")
            if not _finite(el.global_inhibition):
                raise ArchitectureError(f"{where}: global_inhibition must be finite, got {el.global_inhibition}")
            if el.convolution not in ("auto", "direct", "fft"):
                raise ArchitectureError(f"{where}: convolution must be auto, direct or fft, got {el.convolution!r}")
            if el.kernel is not None:
                try:
                    el.kernel.validate(el.shape, where)
                except ValueError as err:
                    raise ArchitectureError(str(err)) from None
        if isinstance(el, Field | ExternalInput) and el.precision not in PRECISIONS:
            raise ArchitectureError(f"{where}: precision must be double or single, got {el.precision!r}")
        if isinstance(el, GaussInput):
            if len(el.center) != len(el.shape):
                raise ArchitectureError(f"{where}: center has {len(el.center)} values for shape {el.shape}")
            sig = (el.sigma,) * len(el.shape) if isinstance(el.sigma, int | float) else tuple(el.sigma)
            if len(sig) != len(el.shape) or not all(_finite(s) and s > 0 for s in sig):
                raise ArchitectureError(f"{where}: sigma must be positive, one per dimension, got {el.sigma!r}")
            if not _finite(el.amplitude) or not all(_finite(c) for c in el.center):
                raise ArchitectureError(f"{where}: amplitude and center must be finite")
        if isinstance(el, MemoryTrace):
            src = self._need(el.source, where, "source")
            if not isinstance(src, DYNAMIC):
                raise ArchitectureError(f"{where}: source '{el.source}' must be a Field or Node")
            check_tau(where, "tau_build", el.tau_build, dt)
            check_tau(where, "tau_decay", el.tau_decay, dt)
        if isinstance(el, HebbianCoupling):
            for role in ("pre", "post"):
                src = self._need(getattr(el, role), where, role)
                if not isinstance(src, DYNAMIC):
                    raise ArchitectureError(f"{where}: {role} '{getattr(el, role)}' must be a Field or Node")
            check_tau(where, "tau_learn", el.tau_learn, dt)
            if el.gate is not None:
                self._need_scalar(el.gate, where, "gate")
            if not (_finite(el.gate_gain) and el.gate_gain >= 0):
                raise ArchitectureError(f"{where}: gate_gain must be >= 0, got {el.gate_gain}")
            if el.gate_gain * dt >= el.tau_learn:
                raise ArchitectureError(
                    f"{where}: tau_learn={el.tau_learn} must exceed gate_gain * dt={el.gate_gain * dt} (Euler)"
                )
            if not (_finite(el.threshold) and 0 <= el.threshold < 1):
                raise ArchitectureError(f"{where}: threshold must be in [0, 1), got {el.threshold}")
            if el.readout not in ("post", "pre"):
                raise ArchitectureError(f"{where}: readout must be 'post' or 'pre', got {el.readout!r}")
            _check_gate_floor(where, el.gate_floor, el.gate)

    def _check_connection(self, conn: Connection) -> None:
        where = f"connection '{conn.source}' -> '{conn.target}'"
        self._need(conn.source, where, "source")
        target = self._need(conn.target, where, "target")
        if not isinstance(target, DYNAMIC):
            raise ArchitectureError(f"{where}: target '{conn.target}' must be a Field or Node")
        if not _finite(conn.weight):
            raise ArchitectureError(f"{where}: weight must be finite, got {conn.weight}")
        if conn.gate is not None:
            self._need_scalar(conn.gate, where, "gate")
        _check_gate_floor(where, conn.gate_floor, conn.gate)
        src_shape, tgt_shape = self.shape_of(conn.source), self.shape_of(conn.target)
        if conn.pattern is not None:
            pat = self._need(conn.pattern, where, "pattern")
            if not isinstance(pat, GaussInput | ExternalInput) or self.shape_of(conn.pattern) != src_shape:
                raise ArchitectureError(
                    f"{where}: pattern '{conn.pattern}' must be an input of the source's shape {src_shape}"
                )
        if conn.projection is not None:
            projected_shape(conn.projection, src_shape, tgt_shape, where)
        elif src_shape != tgt_shape and src_shape != ():
            raise ArchitectureError(
                f"{where}: source shape {src_shape} does not match target shape {tgt_shape} (give a Projection)"
            )
        if conn.kernel is not None:
            if tgt_shape == ():
                raise ArchitectureError(f"{where}: a connection kernel needs a target with dimensions")
            try:
                conn.kernel.validate(tgt_shape, where)
            except ValueError as err:
                raise ArchitectureError(str(err)) from None


def projected_shape(p: Projection, src: Shape, tgt: Shape, where: str) -> None:
    """Check that projection ``p`` takes a ``src``-shaped output onto ``tgt``."""
    if p.contraction not in ("sum", "max"):
        raise ArchitectureError(f"{where}: contraction must be 'sum' or 'max', got {p.contraction!r}")
    if len(p.dims) != len(src):
        raise ArchitectureError(f"{where}: projection dims {p.dims} must list one entry per source dimension {src}")
    mapped = [d for d in p.dims if d is not None]
    if len(set(mapped)) != len(mapped):
        raise ArchitectureError(f"{where}: projection dims {p.dims} map two source dimensions to one target dimension")
    for i, d in enumerate(p.dims):
        if d is None:
            continue
        if not (isinstance(d, int) and 0 <= d < len(tgt)):
            raise ArchitectureError(f"{where}: projection dims[{i}]={d} is not a dimension of target shape {tgt}")
        if src[i] != tgt[d]:
            raise ArchitectureError(
                f"{where}: source dimension {i} has {src[i]} cells but target dimension {d} has {tgt[d]}"
            )


@dataclass(frozen=True)
class Network:
    """A validated, immutable architecture with its step dt: what a :class:`Simulator` runs."""

    elements: dict[str, Element]
    connections: tuple[Connection, ...]
    dt: float

    def shape_of(self, name: str) -> Shape:
        return output_shape(self.elements, name)
