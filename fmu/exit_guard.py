"""A guard against an exit-time use-after-free in pythonfmu's binaries (pythonfmu 0.7, pythonfmu3 0.3; Linux).

pythonfmu's library keeps its interpreter state in a namespace-scope ``std::shared_ptr`` and clears it again from an
ELF destructor (``finalizePythonInterpreter``). The library is still loaded when the host process exits (the hosts'
dlclose does not unload it), and at exit the exit handlers run before the ELF destructors: the shared_ptr's C++
destructor frees its control block first, then the ELF destructor releases that block again. That is a write into
freed heap memory; now and then it corrupts malloc's lists, and the host aborts on its way out ("corrupted
double-linked list", seen with fmpy and libcosim; valgrind shows the read of the freed block every time).

:func:`install` registers the library's own ``finalizePythonInterpreter`` as an exit handler once the library is
loaded. Exit handlers run in reverse order of registration, so it runs while the shared_ptr is still alive, and the
destructor and the ELF destructor after it find an empty pointer. The handle opened here keeps the library mapped
until then.
"""

from __future__ import annotations

import ctypes
import os
import sys
from pathlib import Path

_guarded: dict[str, ctypes.CDLL] = {}


def install(resources: str | os.PathLike) -> list[str]:
    """Guard every loaded binary of the unit whose ``resources`` folder is given; returns the binaries guarded by
    this call (none if they already are, if none is loaded - e.g. at build time - or off Linux)."""
    if not sys.platform.startswith("linux"):
        return []
    libc = ctypes.CDLL(None)
    register = libc.__cxa_atexit
    register.argtypes = [ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p]
    register.restype = ctypes.c_int
    done = []
    for path in sorted((Path(resources).parent / "binaries").glob("*/*.so")):
        key = str(path.resolve())
        if key in _guarded:
            continue
        try:
            lib = ctypes.CDLL(key, mode=os.RTLD_NOW | os.RTLD_NOLOAD)  # only a binary the host has loaded
        except OSError:
            continue
        finalize = getattr(lib, "finalizePythonInterpreter", None)
        if finalize is None:  # e.g. the FMI 2.0 unit's front library (fmu/status_shim.c)
            continue
        if register(ctypes.cast(finalize, ctypes.c_void_p), None, None) != 0:
            continue
        _guarded[key] = lib
        done.append(key)
    return done


def guarded() -> list[str]:
    """The binaries guarded in this process so far."""
    return sorted(_guarded)
