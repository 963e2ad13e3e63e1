"""argparse types shared by every ``lookreach`` command: a bad number is refused when the arguments are parsed,
with a message naming the argument, before anything starts."""

from __future__ import annotations

import argparse
import math

#: The largest seed: numpy's generators take any non-negative integer, the FMU's parameter is an FMI Integer (int32).
MAX_SEED = 2**31 - 1


def _integer(text: str, what: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected {what}, got {text!r}") from None


def positive_int(text: str) -> int:
    n = _integer(text, "a positive integer")
    if n <= 0:
        raise argparse.ArgumentTypeError(f"expected a positive integer, got {n}")
    return n


def non_negative_int(text: str) -> int:
    n = _integer(text, "an integer >= 0")
    if n < 0:
        raise argparse.ArgumentTypeError(f"expected an integer >= 0, got {n}")
    return n


def seed(text: str) -> int:
    """A noise seed: an integer in 0 .. 2^31 - 1."""
    n = _integer(text, f"an integer seed in 0..{MAX_SEED}")
    if not 0 <= n <= MAX_SEED:
        raise argparse.ArgumentTypeError(f"expected an integer seed in 0..{MAX_SEED}, got {n}")
    return n


def positive_float(text: str) -> float:
    """A finite number > 0 (NaN and infinities are refused)."""
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text!r}") from None
    if not (math.isfinite(x) and x > 0):
        raise argparse.ArgumentTypeError(f"expected a positive number, got {text}")
    return x


def finite_float(text: str) -> float:
    try:
        x = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(x):
        raise argparse.ArgumentTypeError(f"expected a finite number, got {text}")
    return x
