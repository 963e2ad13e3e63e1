"""Output non-linearities f(u) of Eq. (1).

Both write into a caller-provided buffer, so a simulator step allocates nothing field-sized.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class AbsSigmoid:
    """cedar's default: f(u) = 1/2 (1 + s / (1 + |s|)), s = beta (u - threshold). Cheap (no exp), slow tails."""

    beta: float = 100.0
    threshold: float = 0.0

    def apply(self, u: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
        if self.threshold:
            np.subtract(u, self.threshold, out=scratch)
            np.multiply(scratch, self.beta, out=scratch)
        else:
            np.multiply(u, self.beta, out=scratch)
        np.abs(scratch, out=out)
        np.add(out, 1.0, out=out)
        np.divide(scratch, out, out=out)
        np.multiply(out, 0.5, out=out)
        np.add(out, 0.5, out=out)
        return out

    def inverse(self, y: float) -> float:
        """The u where f(u) = y, for 0 < y < 1."""
        _check_level(y)
        s = 2.0 * y - 1.0
        return self.threshold + s / (1.0 - abs(s)) / self.beta


@dataclass(frozen=True)
class Logistic:
    """COSIVINA's default: f(u) = 1 / (1 + exp(-beta (u - threshold)))."""

    beta: float = 4.0
    threshold: float = 0.0

    def apply(self, u: np.ndarray, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
        np.subtract(self.threshold, u, out=scratch)
        np.multiply(scratch, self.beta, out=scratch)
        # exp overflows to inf for very negative u, and 1/(1+inf) = 0 is the right limit.
        with np.errstate(over="ignore"):
            np.exp(scratch, out=scratch)
        np.add(scratch, 1.0, out=scratch)
        np.divide(1.0, scratch, out=out)
        return out

    def inverse(self, y: float) -> float:
        """The u where f(u) = y, for 0 < y < 1."""
        _check_level(y)
        return self.threshold - math.log(1.0 / y - 1.0) / self.beta


def _check_level(y: float) -> None:
    if not 0.0 < y < 1.0:
        raise ValueError(f"a sigmoid's output level must lie in (0, 1), got {y}")


Sigmoid = AbsSigmoid | Logistic


def sigmoid_value(sigmoid: Sigmoid, u: float | np.ndarray) -> np.ndarray:
    """f(u) for a scalar or array (allocating; for tests, plots and set-up, not the step loop)."""
    arr = np.asarray(u, dtype=float)
    out = np.empty_like(arr)
    return sigmoid.apply(arr, out, np.empty_like(arr))


def validate_sigmoid(sigmoid: Sigmoid, where: str) -> None:
    if not isinstance(sigmoid, AbsSigmoid | Logistic):
        raise TypeError(f"{where}: sigmoid must be AbsSigmoid or Logistic, got {type(sigmoid).__name__}")
    if not (np.isfinite(sigmoid.beta) and sigmoid.beta > 0):
        raise ValueError(f"{where}: sigmoid beta must be positive and finite, got {sigmoid.beta}")
    if not np.isfinite(sigmoid.threshold):
        raise ValueError(f"{where}: sigmoid threshold must be finite, got {sigmoid.threshold}")
