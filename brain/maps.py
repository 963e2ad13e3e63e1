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
    except OSError as err:  # a folder of that name, a full disk: named by the file asked for
        Path(tmp).unlink(missing_ok=True)
        raise MapsError(f"{path}: cannot write there ({err.strerror or err})") from None
    except BaseException:
        Path(tmp).unlink(missing_ok=True)
        raise
    return path


#: A map is at most this large (the 4-D reach map is ~15 MB): an array header claiming more is not a map, and must
#: not be allocated (a crafted file could claim terabytes).
MAX_MAP_BYTES = 1 << 30


_HEADER_READERS = {(1, 0): np.lib.format.read_array_header_1_0, (2, 0): np.lib.format.read_array_header_2_0}


def _check_members(path: Path, archive: zipfile.ZipFile) -> None:
    """Each array's header against the archive: a claimed size beyond ``MAX_MAP_BYTES`` or beyond what the member
    holds is refused before anything is allocated."""
    for info in archive.infolist():
        with archive.open(info) as fh:
            try:
                version = np.lib.format.read_magic(fh)
                read_header = _HEADER_READERS.get(version)
                if read_header is None:  # numpy writes 1.0, or 2.0 for very large headers
                    raise ValueError(f"array format version {version}")
                shape, _, dtype = read_header(fh)
            except (ValueError, SyntaxError, TypeError) as err:
                raise MapsError(f"{path}: not a readable lookreach maps file ({info.filename}: {err})") from None
        count = int(np.prod(shape, dtype=object))
        size = count * dtype.itemsize
        if size > MAX_MAP_BYTES or size > info.file_size:  # every member, meta included
            name = info.filename.removesuffix(".npy")
            raise MapsError(
                f"{path}: map '{name}' claims shape {tuple(shape)} ({size} bytes), but its entry holds "
                f"{info.file_size} bytes (at most {MAX_MAP_BYTES} are read): not a readable lookreach maps file"
            )


def load_maps(path: str | Path, expect: dict[str, tuple[int, ...]] | None = None) -> tuple[dict[str, np.ndarray], dict]:
    """Maps and metadata; ``expect`` gives the shapes this architecture needs (a mismatch is an error)."""
    path = Path(path)
    if not path.is_file():
        if path.is_symlink() and not path.exists():
            raise MapsError(f"{path}: a symbolic link to nothing readable (a missing target, or a loop)")
        raise MapsError(f"{path}: {'not a file' if path.exists() else 'no such maps file'}")
    try:
        with path.open("rb") as fh:
            magic = fh.read(4)
    except OSError as err:
        raise MapsError(f"{path}: cannot read ({err.strerror or err})") from None
    if magic[:2] != b"PK":  # an .npz is a zip archive; numpy would try other formats and talk of pickles
        raise MapsError(f"{path}: not a readable lookreach maps file (not an .npz archive)")
    try:
        with zipfile.ZipFile(path) as archive:
            _check_members(path, archive)
        with np.load(path, allow_pickle=False) as data:
            raw = data["meta"]
            if raw.dtype.kind != "U" or raw.shape != ():
                raise MapsError(f"{path}: not a readable lookreach maps file (its meta is not text)")
            try:
                meta = jsondoc.parse(str(raw))
            except ValueError as err:
                raise MapsError(f"{path}: not a readable lookreach maps file (its meta is not JSON: {err})") from None
            maps = {k: data[k] for k in data.files if k != "meta"}
    except MapsError:
        raise
    except (OSError, EOFError, ValueError, KeyError, MemoryError, zipfile.BadZipFile) as err:
        raise MapsError(f"{path}: not a readable lookreach maps file ({err or type(err).__name__})") from None
    if not isinstance(meta, dict):
        raise MapsError(f"{path}: not a readable lookreach maps file (its meta is not a JSON object)")
    if meta.get("format") != FORMAT:
        raise MapsError(f"{path}: not a lookreach maps file (format {jsondoc.shorten(meta.get('format'))})")
    version = meta.get("format_version")
    if type(version) is not int or version != FORMAT_VERSION:  # not True, 1.0 or "1"
        raise MapsError(
            f"{path}: maps format version {jsondoc.shorten(version)}, this lookreach reads {FORMAT_VERSION}"
        )
    for name, arr in maps.items():
        if arr.dtype.kind not in "fiu":  # complex, strings, ...: a map holds real weights
            raise MapsError(f"{path}: map '{name}' holds {arr.dtype} values, not real numbers")
        if not np.all(np.isfinite(arr)):
            raise MapsError(f"{path}: map '{name}' contains NaN or inf")
    shapes = meta.get("shapes")
    if not isinstance(shapes, dict) or set(shapes) != set(maps):
        raise MapsError(f"{path}: its meta's 'shapes' does not list the maps it holds ({sorted(maps)})")
    for name, arr in maps.items():
        if shapes[name] != list(arr.shape):
            raise MapsError(
                f"{path}: map '{name}' has shape {arr.shape}, its meta says {jsondoc.shorten(shapes[name])}"
            )
    for name, shape in (expect or {}).items():
        if name not in maps:
            raise MapsError(f"{path}: map '{name}' is missing (has {sorted(maps)})")
        if tuple(maps[name].shape) != tuple(shape):
            raise MapsError(f"{path}: map '{name}' has shape {maps[name].shape}, this architecture needs {shape}")
    return maps, meta
