"""Saving and loading learned maps: atomically, with metadata, and with clear errors for bad files.

A maps file is a numpy ``.npz`` with one array per map and a JSON ``meta`` entry (format version, lookreach
version, the map shapes and the parameters they were learned with). It is written to a temporary file in the same
folder and renamed over the target, so a crash never leaves a half-written file.
"""

from __future__ import annotations

import json
import os
import tempfile
import zipfile
from pathlib import Path

import numpy as np

from lookreach import __version__, jsondoc

FORMAT = "lookreach-maps"
FORMAT_VERSION = 1


class MapsError(ValueError):
    """A maps file that cannot be used: missing, corrupted, or learned for another architecture."""


def save_maps(path: str | Path, maps: dict[str, np.ndarray], meta: dict) -> Path:
    path = Path(path)
    for name, arr in maps.items():
        if not np.all(np.isfinite(arr)):
            raise MapsError(f"refusing to save map '{name}': it contains NaN or inf")
    header = {
        "format": FORMAT,
        "format_version": FORMAT_VERSION,
        "lookreach": __version__,
        "shapes": {k: list(v.shape) for k, v in maps.items()},
        **meta,
    }
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    except OSError as err:  # named by the file asked for, not by the temporary one
        raise MapsError(f"{path}: cannot write there ({err.strerror or err})") from None
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez(fh, meta=np.array(json.dumps(header)), **maps)
            fh.flush()
            os.fsync(fh.fileno())
        os.replace(tmp, path)
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


def load_maps(path: str | Path, expect: dict[str, tuple[int, ...]] | None = None) -> tuple[dict[str, np.ndarray], dict]:
    """Maps and metadata; ``expect`` gives the shapes this architecture needs (a mismatch is an error)."""
    path = Path(path)
    if not path.is_file():
        raise MapsError(f"{path}: {'not a file' if path.exists() else 'no such maps file'}")
    try:
        with path.open("rb") as fh:
            magic = fh.read(4)
    except OSError as err:
        raise MapsError(f"{path}: cannot read ({err.strerror or err})") from None
    if magic[:2] != b"PK":  # an .npz is a zip archive; numpy would try other formats and talk of pickles
        raise MapsError(f"{path}: not a readable lookreach maps file (not an .npz archive)")
    try:
        with np.load(path, allow_pickle=False) as data:
            meta = jsondoc.parse(str(data["meta"]))
            maps = {k: data[k] for k in data.files if k != "meta"}
    except (OSError, EOFError, ValueError, KeyError, zipfile.BadZipFile) as err:
        raise MapsError(f"{path}: not a readable lookreach maps file ({err or type(err).__name__})") from None
    if not isinstance(meta, dict):
        raise MapsError(f"{path}: not a readable lookreach maps file (its meta is not a JSON object)")
    if meta.get("format") != FORMAT:
        raise MapsError(f"{path}: not a lookreach maps file (format {meta.get('format')!r})")
    if meta.get("format_version") != FORMAT_VERSION:
        raise MapsError(
            f"{path}: maps format version {meta.get('format_version')}, this lookreach reads {FORMAT_VERSION}"
        )
    for name, arr in maps.items():
        if arr.dtype.kind not in "fiu":  # complex, strings, ...: a map holds real weights
            raise MapsError(f"{path}: map '{name}' holds {arr.dtype} values, not real numbers")
        if not np.all(np.isfinite(arr)):
            raise MapsError(f"{path}: map '{name}' contains NaN or inf")
    for name, shape in (expect or {}).items():
        if name not in maps:
            raise MapsError(f"{path}: map '{name}' is missing (has {sorted(maps)})")
        if tuple(maps[name].shape) != tuple(shape):
            raise MapsError(f"{path}: map '{name}' has shape {maps[name].shape}, this architecture needs {shape}")
    return maps, meta
