"""The Dynamic Neural Field engine.

Declare elements and connections in an :class:`Architecture`, ``build(dt)`` it into a :class:`Network`, and step it
with a :class:`Simulator`::

    arch = Architecture()
    arch.add(Field("u", (100,), kernel=Kernel.mexican_hat(1.5, 3, 0.75, 6), global_inhibition=-0.01))
    arch.add(GaussInput("stim", (100,), amplitude=6.0, center=(40,)))
    arch.connect("stim", "u")
    sim = Simulator(arch.build(dt=0.01), seed=1)
    sim.run(100)
"""

from brain.dnf.architecture import Architecture, ArchitectureError, Network, check_tau
from brain.dnf.elements import (
    Connection,
    ExternalInput,
    Field,
    GaussInput,
    HebbianCoupling,
    MemoryTrace,
    Node,
    Projection,
)
from brain.dnf.kernels import Gauss, Kernel
from brain.dnf.sigmoids import AbsSigmoid, Logistic, sigmoid_value
from brain.dnf.simulator import InputError, Simulator, Snapshot

__all__ = [
    "AbsSigmoid",
    "Architecture",
    "ArchitectureError",
    "check_tau",
    "Connection",
    "ExternalInput",
    "Field",
    "Gauss",
    "GaussInput",
    "HebbianCoupling",
    "InputError",
    "Kernel",
    "Logistic",
    "MemoryTrace",
    "Network",
    "Node",
    "Projection",
    "Simulator",
    "Snapshot",
    "sigmoid_value",
]
