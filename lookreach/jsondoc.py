"""Reading JSON documents a user or another process wrote: every malformed one is a ValueError with a message.

``json.loads`` has two ways to fail that are not ``JSONDecodeError``: a document nested deeper than the interpreter's
recursion limit raises RecursionError, and an integer literal too large for a float (hundreds of digits) parses as
an int that ``math.isfinite`` refuses with OverflowError. Both are bad input, not bugs, and must get the message
every other bad file gets. A key given twice in one object, which ``json`` resolves silently to the last value, is
refused too: in a hand-written scene or targets file it is a typo, not a choice.
"""

from __future__ import annotations

import json
import math
import numbers
from pathlib import Path

#: A scene or targets file is a few kB (10,000 targets ~ 0.4 MB): anything far larger is not one, and a stream that
#: never ends (``/dev/zero``) must not be read into memory whole.
MAX_FILE_BYTES = 16 * 1024 * 1024


def _unique_keys(pairs: list[tuple[str, object]]) -> dict:
    out: dict = {}
    for key, value in pairs:
        if key in out:
            raise ValueError(f"key {key!r} appears twice in one object")
        out[key] = value
    return out


def parse(text: str | bytes) -> object:
    """``json.loads(text)``; a document nested too deeply, or with a key twice in one object, raises ValueError like
    any other malformed one."""
    try:
        return json.loads(text, object_pairs_hook=_unique_keys)
    except RecursionError:
        raise ValueError("nested too deeply to be read") from None


def read_text(path: str | Path, limit: int = MAX_FILE_BYTES) -> str:
    """The UTF-8 text of a file a user names, read up to ``limit`` bytes: a longer file (or an endless stream) raises
    ValueError saying so, text that is not UTF-8 UnicodeDecodeError, a file that cannot be read OSError."""
    with open(path, "rb") as f:
        data = f.read(limit + 1)
    if len(data) > limit:
        raise ValueError(f"{path} is larger than {limit // (1024 * 1024)} MB: not a file of this kind")
    return data.decode("utf-8")


def is_finite_number(value: object) -> bool:
    """True for a real number (an int or float as JSON gives them, or a numpy scalar; not a bool) that is a finite
    float: NaN, infinities and integers too large for a float are not."""
    if isinstance(value, bool) or not isinstance(value, numbers.Real):
        return False
    try:
        return math.isfinite(value)
    except OverflowError:
        return False


def shorten(value: object, limit: int = 60) -> str:
    """``repr(value)`` for a message, cut to ``limit`` characters: a bad value may be a 400-digit number, a list of
    200,000 entries or a 2 MB name, and an error reply or log line must not carry it whole."""
    text = repr(value)
    return text if len(text) <= limit else text[: limit - 3] + "..."
