"""Conversions between space codes (peaks in fields) and rate codes (numbers), cedar's SpaceToRate/RateToSpace.

A field's peak position is read out as the centroid of its supra-threshold output; a number becomes a field input as
a Gaussian centred on the corresponding cell. ``Axis`` maps a physical range (e.g. pan angle in rad) onto cells.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

SCALES = ("linear", "log")


@dataclass(frozen=True)
class Axis:
    """A field dimension of ``cells`` cells covering [low, high].

    ``scale="linear"``: cell centres at low + (i + 1/2) step. ``scale="log"``: the cells are uniform in ln(value)
    (centres at low (high / low)^((i + 1/2) / cells)), so that a cell covers a range proportional to its value, as
    cortical maps magnify small eccentricities; it needs 0 < low. Values at or below zero map to a cell far below
    the axis (no input reaches the field from there)."""

    low: float
    high: float
    cells: int
    scale: str = "linear"

    def __post_init__(self) -> None:
        if self.scale not in SCALES:
            raise ValueError(f"axis scale must be one of {SCALES}, got {self.scale!r}")
        if not (math.isfinite(self.low) and math.isfinite(self.high) and self.low < self.high):
            raise ValueError(f"axis needs finite low < high, got [{self.low}, {self.high}]")
        if self.scale == "log" and self.low <= 0:
            raise ValueError(f"a log-scaled axis needs low > 0, got {self.low}")
        if isinstance(self.cells, bool) or int(self.cells) != self.cells or self.cells < 1:
            raise ValueError(f"axis needs a whole number of cells >= 1, got {self.cells!r}")

    @property
    def step(self) -> float:
        """Width of a cell: in the value (linear) or in its logarithm (log)."""
        if self.scale == "log":
            return math.log(self.high / self.low) / self.cells
        return (self.high - self.low) / self.cells

    def to_cell(self, value: float) -> float:
        if self.scale == "log":
            return math.log(max(value, _TINY) / self.low) / self.step - 0.5
        return (value - self.low) / self.step - 0.5

    def to_value(self, cell: float) -> float:
        if self.scale == "log":
            return self.low * math.exp((cell + 0.5) * self.step)
        return self.low + (cell + 0.5) * self.step

    def meta(self) -> list:
        """How a maps file records the axis: [low, high, cells], and the scale when it is not linear."""
        return [self.low, self.high, self.cells] + ([self.scale] if self.scale != "linear" else [])


_TINY = 1e-300  # ln(1e-300) ~ -690: a value at or below zero lands hundreds of cells below a log axis, finitely


def centroid(output: np.ndarray, threshold: float = 0.1) -> tuple[np.ndarray, float]:
    """Centroid [cells] of ``output`` - ``threshold`` where positive, and that mass (nan and 0 if none).

    Subtracting the threshold (rather than cutting at it) makes the estimate move continuously as a peak moves
    between cells, and keeps the sigmoid's resting tails from pulling it towards the middle of the field."""
    # np.add.reduce is what ndarray.sum calls (the same sums), without its Python wrappers: a few of these run on
    # every field read out every step.
    w = np.maximum(output - threshold, 0.0)
    mass = float(np.add.reduce(w, axis=None))
    if mass <= 0.0:
        return np.full(output.ndim, np.nan), 0.0
    pos = [
        float(np.add.reduce(np.add.reduce(w, axis=tuple(j for j in range(output.ndim) if j != k)) * np.arange(n)))
        / mass
        for k, n in enumerate(output.shape)
    ]
    return np.array(pos), mass


def activation_centroid(u: np.ndarray, sigmoid, level: float) -> tuple[np.ndarray, float]:
    """Centroid [cells] of a field over the region where its output exceeds ``level``, weighted by how far the
    activation ``u`` rises above that level there (nan and 0 if the output stays below it).

    Where a strong input saturates the output, the output is a flat plateau and its centroid is the middle of the
    plateau's extent, wherever the input peaks inside it; the activation keeps the input's shape.
    """
    return centroid(u, threshold=sigmoid.inverse(level))


def block_pool(output: np.ndarray, blocks: tuple[int, ...]) -> np.ndarray:
    """Sum over non-overlapping blocks (each dimension's size must be a multiple of its block)."""
    shape = []
    for n, b in zip(output.shape, blocks, strict=True):
        shape += [n // b, b]
    return output.reshape(shape).sum(axis=tuple(range(1, 2 * output.ndim, 2)))
