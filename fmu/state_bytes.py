"""Serialised FMU states (FMI's serialise / deserialise): a unit's state as bytes, and bytes back to a state.

The bytes are a header line, ``lookreach-fmu-state <format> <version>``, then a pickle of the state in which every
numpy array and scalar is stored as ``.npy`` bytes (``numpy.save`` without pickles) instead of numpy's own pickle
(whose ``dtype.__setstate__`` would let crafted bytes build arrays that point anywhere in memory). The pickle is read
by an unpickler that builds only built-in containers and a fixed list of the project's dataclasses (:data:`CLASSES`:
the ones a state holds); it imports nothing and calls nothing else, so bytes that name anything else are refused.

Reading and writing never raise, because an exception inside pythonfmu's serialise / deserialise call is fatal and
leaves the instance unusable (fmu/README.md, "Bad input"): bytes that are not a state this version of the unit wrote
give an :class:`Unreadable` that says why, which the unit refuses when it is set. The FMI 2 unit's front library,
which asks the unit right after each call whether it was refused, reports it at once through
:func:`take_unreadable`; every other call into a unit clears that reason (:func:`forget_unreadable`).
"""

from __future__ import annotations

import dataclasses
import io
import pickle
import threading
from dataclasses import dataclass

import numpy as np

from brain.controller import BrainConfig
from brain.dnf.simulator import Snapshot
from brain.reaching.arm import Obstacle
from lookreach import __version__
from lookreach.interfaces import CameraIntrinsics, Command

FORMAT = 2
MAGIC = b"lookreach-fmu-state"


@dataclass(frozen=True)
class Unreadable:
    """What deserialising bytes that are no state of this unit gives: setting it is refused with ``reason``."""

    reason: str


def _config_classes(value, found: set) -> set:
    """The dataclasses in a configuration (its own and those of its fields, recursively)."""
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        found.add(type(value))
        for f in dataclasses.fields(value):
            _config_classes(getattr(value, f.name), found)
    elif isinstance(value, list | tuple):
        for v in value:
            _config_classes(v, found)
    return found


#: The classes a state may hold: the brain's configuration (with its parameter blocks), the simulator's snapshot,
#: the interfaces' values, the arm's obstacles, and Unreadable itself (a refused state serialised again).
CLASSES: dict[tuple[str, str], type] = {
    (c.__module__, c.__qualname__): c
    for c in _config_classes(BrainConfig(), set()) | {Snapshot, Obstacle, CameraIntrinsics, Command, Unreadable}
}

_last = threading.local()


def forget_unreadable() -> None:
    """Clear the reason kept for :func:`take_unreadable`: every call into a unit but that question does, so that a
    reason nobody asked for at once (an FMI 3 unit's, or one built without the front library) is never reported by
    the next call that is asked about."""
    _last.unreadable = None


def take_unreadable() -> str | None:
    """The reason the last serialise / deserialise of this thread failed (None if it did not); cleared on reading.
    The FMI 2 unit's front library asks right after the call it checks."""
    reason = getattr(_last, "unreadable", None)
    _last.unreadable = None
    return reason


class _Pickler(pickle.Pickler):
    def persistent_id(self, obj):
        if isinstance(obj, np.ndarray | np.generic):
            buf = io.BytesIO()
            np.save(buf, np.asarray(obj), allow_pickle=False)
            return ("scalar" if isinstance(obj, np.generic) else "array", buf.getvalue())
        if isinstance(obj, np.dtype):
            if obj.hasobject or obj.fields is not None:
                raise TypeError(f"a dtype {obj} (objects or fields) cannot be stored")
            return ("dtype", obj.str)
        return None


class _Unpickler(pickle.Unpickler):
    def find_class(self, module: str, name: str):
        cls = CLASSES.get((module, name))
        if cls is None:
            raise pickle.UnpicklingError(f"it names {module}.{name}, which no state of this unit holds")
        return cls

    def persistent_load(self, pid):
        if not (isinstance(pid, tuple) and len(pid) == 2 and isinstance(pid[1], bytes | str)):
            raise pickle.UnpicklingError(f"unknown stored value {str(pid)[:60]}")
        kind, payload = pid
        if kind == "dtype" and isinstance(payload, str):
            dtype = np.dtype(payload)
            if dtype.hasobject or dtype.fields is not None:
                raise pickle.UnpicklingError(f"a dtype {dtype} (objects or fields) is no state's")
            return dtype
        if kind in ("array", "scalar") and isinstance(payload, bytes):
            array = np.load(io.BytesIO(payload), allow_pickle=False)
            if kind == "scalar":
                if array.ndim != 0:
                    raise pickle.UnpicklingError(f"a scalar of shape {array.shape}")
                return array[()]
            return array
        raise pickle.UnpicklingError(f"unknown stored value {kind!r}")


def _header() -> bytes:
    return f"{MAGIC.decode()} {FORMAT} {__version__}\n".encode()


def to_bytes(state) -> bytes:
    """The header and the pickle of ``state``; a state that cannot be written gives an :class:`Unreadable`'s."""
    forget_unreadable()
    try:
        buf = io.BytesIO()
        _Pickler(buf, protocol=pickle.HIGHEST_PROTOCOL).dump(state)
        return _header() + buf.getvalue()
    except BaseException as err:  # noqa: BLE001 - nothing may reach pythonfmu
        reason = f"the state could not be serialised: {type(err).__name__}: {err}"
        _last.unreadable = reason
        return _header() + pickle.dumps(Unreadable(reason))


def from_bytes(data) -> object:
    """The state in ``data``, or an :class:`Unreadable` saying why there is none (its reason also kept for
    :func:`take_unreadable`)."""
    forget_unreadable()
    try:
        state = _read(bytes(data))
    except BaseException as err:  # noqa: BLE001 - nothing may reach pythonfmu (SystemExit, RecursionError, ...)
        state = Unreadable(f"not a serialised state of this unit: {err}")
    if isinstance(state, Unreadable):  # also one that was serialised as such
        _last.unreadable = state.reason
    return state


def _read(data: bytes):
    end = data.find(b"\n", 0, 200)
    fields = data[:end].split(b" ") if end > 0 else []
    if len(fields) != 3 or fields[0] != MAGIC:
        raise ValueError(f"it does not start with the header {MAGIC.decode()!r} ({len(data)} bytes)")
    fmt, version = fields[1].decode(errors="replace"), fields[2].decode(errors="replace")
    if fmt != str(FORMAT) or version != __version__:
        raise ValueError(f"it was written by lookreach {version} (format {fmt}); this unit is {__version__}")
    try:
        return _Unpickler(io.BytesIO(data[end + 1 :])).load()
    except BaseException as err:  # noqa: BLE001 - truncated, corrupted or foreign: all mean the same here
        raise ValueError(f"its pickle does not load ({type(err).__name__}: {err})") from None
