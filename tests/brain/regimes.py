"""Shared helpers for the engine's regime tests: small 2-D fields in the three classic DFT regimes."""

from __future__ import annotations

import numpy as np

from brain.dnf import Architecture, Field, GaussInput, Kernel, Simulator

SHAPE = (50, 50)
# Parameter sets for the three regimes (normalised kernels: a component's amplitude is its integral).
DETECTION = dict(h=-5.0, kernel=Kernel.mexican_hat(4.0, 3.0, 1.5, 6.0))
SELECTION = dict(h=-5.0, kernel=Kernel.gauss(15.0, 3.0), global_inhibition=-0.1, noise=0.1)
MEMORY = dict(h=-5.0, kernel=Kernel.mexican_hat(20.0, 3.0, 12.0, 6.0))


def count_peaks(u: np.ndarray, level: float = 0.0) -> int:
    """Number of 4-connected regions where u > level."""
    above = u > level
    labels = np.zeros(u.shape, dtype=int)
    n = 0
    for start in zip(*np.nonzero(above), strict=True):
        if labels[start]:
            continue
        n += 1
        stack = [start]
        labels[start] = n
        while stack:
            i = stack.pop()
            for d in range(u.ndim):
                for s in (-1, 1):
                    j = list(i)
                    j[d] += s
                    j = tuple(j)
                    if all(0 <= j[k] < u.shape[k] for k in range(u.ndim)) and above[j] and not labels[j]:
                        labels[j] = n
                        stack.append(j)
    return n


def field_with_inputs(params: dict, stimuli: list[tuple[float, tuple[float, float]]], seed: int = 0) -> Simulator:
    arch = Architecture()
    arch.add(Field("u", SHAPE, **params))
    for i, (amp, centre) in enumerate(stimuli):
        arch.add(GaussInput(f"s{i}", SHAPE, amplitude=amp, center=centre, sigma=3.0))
        arch.connect(f"s{i}", "u")
    return Simulator(arch.build(dt=0.01), seed=seed)
