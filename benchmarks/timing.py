"""Timing helpers: medians over repeated calls, with an optional baseline measured in the same run."""

from __future__ import annotations

import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Figure:
    """One benchmark figure: the median of ``n`` timed runs (and its p99), optionally against a baseline."""

    median: float
    unit: str
    n: int
    p99: float | None = None
    target: float | None = None
    baseline: str | None = None
    baseline_median: float | None = None

    def as_dict(self) -> dict:
        out: dict = {"median": self.median, "unit": self.unit, "n": self.n}
        if self.p99 is not None:
            out["p99"] = self.p99
        if self.target is not None:
            out["target"] = self.target
        if self.baseline is not None and self.baseline_median is not None:
            out["baseline"] = {"name": self.baseline, "median": self.baseline_median}
            out["speedup_vs_baseline"] = self.baseline_median / self.median
        return out


def sample(fn: Callable[[], object], n: int, warmup: int = 20) -> np.ndarray:
    """Wall-clock durations [s] of ``n`` calls of ``fn`` after ``warmup`` untimed calls."""
    for _ in range(warmup):
        fn()
    out = np.empty(n)
    clock = time.perf_counter_ns
    for i in range(n):
        t0 = clock()
        fn()
        out[i] = clock() - t0
    return out * 1e-9


def figure_ms(
    fn: Callable[[], object],
    n: int,
    *,
    target: float | None = None,
    baseline: tuple[str, Callable[[], object], int] | None = None,
    warmup: int = 20,
) -> Figure:
    """Median (and p99) of ``fn`` in milliseconds; ``baseline = (name, fn, n)`` is timed right after it."""
    t = sample(fn, n, warmup) * 1e3
    b_name = b_med = None
    if baseline is not None:
        b_name, b_fn, b_n = baseline
        b_med = float(np.median(sample(b_fn, b_n, min(warmup, 3)) * 1e3))
    return Figure(
        median=float(np.median(t)),
        unit="ms",
        n=n,
        p99=float(np.percentile(t, 99)),
        target=target,
        baseline=b_name,
        baseline_median=b_med,
    )
