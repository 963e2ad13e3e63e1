"""Reading JSON documents a user or another process wrote: every malformed one is a ValueError with a message.

``json.loads`` has two ways to fail that are not ``JSONDecodeError``: a document nested deeper than the interpreter's
recursion limit raises RecursionError, and an integer literal too large for a float (hundreds of digits) parses as
an int that ``math.isfinite`` refuses with OverflowError. Both are bad input, not bugs, and must get the message
every other bad file gets.
"""

from __future__ import annotations

import json
import math


def parse(text: str | bytes) -> object:
    """``json.loads(text)``; a document nested too deeply raises ValueError like any other malformed one."""
    try:
        return json.loads(text)
    except RecursionError:
        raise ValueError("nested too deeply to be read") from None


def is_finite_number(value: object) -> bool:
    """True for an int or float (not a bool) that is a finite float: NaN, infinities and integers too large for a
    float are not."""
    if isinstance(value, bool) or not isinstance(value, int | float):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False
