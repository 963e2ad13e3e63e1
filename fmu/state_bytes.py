"""Serialised FMU states (FMI's serialise / deserialise): a unit's state as bytes, and bytes back to a state.

The bytes are a header line, ``lookreach-fmu-state <format> <version>``, then a pickle of the state. Reading them
never raises, because an exception inside pythonfmu's deserialise call is fatal and leaves the instance unusable
(fmu/README.md, "Bad input"): bytes that are not a state this version of the unit wrote give an :class:`Unreadable`
that says why, which the unit refuses when it is set (and the FMI 2 unit's front library reports at once, through
:func:`take_unreadable`). The pickle is read by an unpickler that builds only what a state holds - numpy arrays
and dtypes, and the dataclasses of the project's own packages - so bytes that name anything else (a function to call,
a class of another library) are refused without running it.
"""

from __future__ import annotations

import dataclasses
import importlib
import io
import pickle
import threading
from dataclasses import dataclass

from lookreach import __version__

FORMAT = 1
MAGIC = b"lookreach-fmu-state"
#: Packages whose dataclasses a state may hold (the brain's snapshots and parameters, the interfaces' values).
OWN_PACKAGES = ("brain", "lookreach", "fmu")
#: The numpy callables pickle uses to rebuild arrays, dtypes and scalars (numpy 1.x and 2.x module names).
NUMPY_GLOBALS = frozenset(
    (module, name)
    for core in ("numpy.core", "numpy._core")
    for module, name in (
        (f"{core}.numeric", "_frombuffer"),
        (f"{core}.multiarray", "_reconstruct"),
        (f"{core}.multiarray", "scalar"),
    )
) | {("numpy", "dtype"), ("numpy", "ndarray")}


@dataclass(frozen=True)
class Unreadable:
    """What deserialising bytes that are no state of this unit gives: setting it is refused with ``reason``."""

    reason: str


_last = threading.local()


def to_bytes(state) -> bytes:
    """The header and a pickle of ``state``."""
    forget_unreadable()  # a call of its own (the front library checks it): no earlier reason may show in it
    header = f"{MAGIC.decode()} {FORMAT} {__version__}\n".encode()
    try:
        return header + pickle.dumps(state, protocol=pickle.HIGHEST_PROTOCOL)
    except Exception as err:  # noqa: BLE001 - must not reach pythonfmu
        return header + pickle.dumps(Unreadable(f"the state could not be serialised: {type(err).__name__}: {err}"))


class _StateUnpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        if (module, name) in NUMPY_GLOBALS:
            return super().find_class(module, name)
        if module.split(".")[0] in OWN_PACKAGES:
            obj = getattr(importlib.import_module(module), name, None)
            if isinstance(obj, type) and dataclasses.is_dataclass(obj):
                return obj
        raise pickle.UnpicklingError(f"it names {module}.{name}, which no state of this unit holds")


def from_bytes(data: bytes):
    """The state in ``data``, or an :class:`Unreadable` saying why there is none (also kept for
    :func:`take_unreadable`)."""
    _last.unreadable = None
    try:
        return _read(bytes(data))
    except Exception as err:  # noqa: BLE001 - must not reach pythonfmu
        reason = f"not a serialised state of this unit: {err}"
        _last.unreadable = reason
        return Unreadable(reason)


def _read(data: bytes):
    end = data.find(b"\n", 0, 200)
    fields = data[:end].split(b" ") if end > 0 else []
    if len(fields) != 3 or fields[0] != MAGIC:
        raise ValueError(f"it does not start with the header {MAGIC.decode()!r} ({len(data)} bytes)")
    fmt, version = fields[1].decode(errors="replace"), fields[2].decode(errors="replace")
    if fmt != str(FORMAT) or version != __version__:
        raise ValueError(f"it was written by lookreach {version} (format {fmt}); this unit is {__version__}")
    try:
        return _StateUnpickler(io.BytesIO(data[end + 1 :])).load()
    except Exception as err:  # noqa: BLE001 - truncated, corrupted or foreign: all mean the same here
        raise ValueError(f"its pickle does not load ({type(err).__name__}: {err})") from err


def take_unreadable() -> str | None:
    """The reason the last :func:`from_bytes` of this thread gave an :class:`Unreadable` (None if it read a state);
    cleared on reading. The FMI 2 unit's front library asks right after the deserialise call it checks."""
    reason = getattr(_last, "unreadable", None)
    _last.unreadable = None
    return reason


def forget_unreadable() -> None:
    """Clear the reason: every other call into a unit does, so that a reason nobody asked for at once (an FMI 3
    unit's, or one built without the front library) is not reported by the next unit that is asked."""
    _last.unreadable = None
