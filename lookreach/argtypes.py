"""argparse types shared by every ``lookreach`` command: a bad number is refused when the arguments are parsed,
with a message naming the argument, before anything starts."""

from __future__ import annotations

import argparse
import math
from collections.abc import Callable
from pathlib import Path

#: The largest seed: numpy's generators take any non-negative integer, the FMU's parameter is an FMI Integer (int32).
MAX_SEED = 2**31 - 1


def _integer(text: str, what: str, low: int, high: int | None = None) -> int:
    """``text`` as an integer in [low, high], else an ArgumentTypeError "expected <what>"."""
    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if n < low or (high is not None and n > high):
        raise argparse.ArgumentTypeError(f"expected {what}, got {n}")
    return n


def _number(text: str, what: str, positive: bool) -> float:
    """``text`` as a finite number (> 0 if ``positive``), else an ArgumentTypeError "expected <what>"."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None
    if not math.isfinite(x) or (positive and x <= 0):
        raise argparse.ArgumentTypeError(f"expected {what}, got {text}")
    return x


def positive_int(text: str) -> int:
    return _integer(text, "a positive integer", 1)


def count(high: int, what: str) -> Callable[[str], int]:
    """An argparse type for a number of ``what`` in 1 .. ``high`` (a run's size: an absurd one is refused at once
    instead of running for days)."""

    def parse(text: str) -> int:
        return _integer(text, f"a number of {what} in 1..{high:,}", 1, high)

    return parse


def non_negative_int(text: str) -> int:
    return _integer(text, "an integer >= 0", 0)


def seed(text: str) -> int:
    """A noise seed: an integer in 0 .. 2^31 - 1."""
    return _integer(text, f"an integer seed in 0..{MAX_SEED}", 0, MAX_SEED)


def positive_float(text: str) -> float:
    """A finite number > 0 (NaN and infinities are refused)."""
    return _number(text, "a positive number", positive=True)


def finite_float(text: str) -> float:
    return _number(text, "a finite number", positive=False)


def path_arg(text: str) -> Path:
    """A file or folder path: not empty (``--report ""`` would name the current folder)."""
    if not text.strip():
        raise argparse.ArgumentTypeError("expected a path, got an empty one")
    return Path(text)
