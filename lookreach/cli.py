"""The ``lookreach`` command line.

Each package contributes its own sub-commands through a ``cli`` module with ``register(subparsers)``; heavy imports
(exudyn, zenoh, pythonfmu) happen inside the command handlers, so ``lookreach --help`` stays fast.
"""

from __future__ import annotations

import argparse
import importlib
import importlib.util
import sys
import tempfile
from pathlib import Path

from lookreach import __version__

# Packages that may add commands, in the order their commands are listed.
COMMAND_MODULES = (
    "lookreach.demo",
    "experiments.cli",
    "body.cli",
    "bridge.cli",
    "fmu.cli",
    "benchmarks.cli",
)


class CliError(Exception):
    """A user error: printed as ``lookreach: error: ...`` with exit status 2, no traceback."""


def output_folder(path: Path, flag: str) -> Path:
    """Make an output folder now, before a run that may take minutes, and check it can be written (a run must not
    fail only when its results are written); CliError naming ``flag`` if not."""
    if path.exists() and not path.is_dir():
        raise CliError(f"{flag}: {path} exists and is not a folder")
    try:
        path.mkdir(parents=True, exist_ok=True)
        with tempfile.NamedTemporaryFile(dir=path, prefix=".lookreach-write-check-"):
            pass
    except OSError as err:
        raise CliError(f"{flag}: cannot write into {path} ({err.strerror or err})") from None
    return path


def output_file(path: Path, flag: str) -> Path:
    """The same for an output file (and the figures written beside it): its folder is made and checked now."""
    if path.is_dir():
        raise CliError(f"{flag}: {path} is a folder, not a file")
    output_folder(path.parent, flag)
    return path


def distinct_paths(
    files: dict[str, Path],
    folders: dict[str, Path] | None = None,
    inputs: dict[str, Path | None] | None = None,
) -> None:
    """Refuse (CliError) outputs that would clobber each other or an input, before anything is written: an output
    file that is an input file (``reach --report maps.npz``), another output, or an output folder, and an output
    file that would have to be the folder of another output (``learn --out o --report o/r.json``). ``inputs`` that
    are None or not existing files are skipped (a shipped scene's name, an option not given)."""

    def resolved(flag: str, path: Path) -> Path:
        try:
            return Path(path).resolve()
        except (OSError, RuntimeError) as err:  # RuntimeError: a symlink loop (Python 3.11)
            raise CliError(f"{flag}: {path}: {err}") from None

    for flag, p in files.items():
        if Path(p).is_dir():  # said first: "a file, but ... would lie inside it" would name the wrong problem
            raise CliError(f"{flag}: {p} is a folder, not a file")
    given = {flag: p for flag, p in (inputs or {}).items() if p is not None and Path(p).is_file()}
    out_files = {flag: resolved(flag, p) for flag, p in files.items()}
    named = [(flag, resolved(flag, p)) for flag, p in given.items()]
    named += [*out_files.items(), *((flag, resolved(flag, p)) for flag, p in (folders or {}).items())]
    for i, (flag, path) in enumerate(named):
        for other_flag, other in named[:i]:
            if path == other:
                raise CliError(f"{flag}: {path} is also {other_flag}: a run must not write over it")
    for flag, mine in out_files.items():
        for other_flag, other in named:
            if other != mine and other.is_relative_to(mine):
                raise CliError(f"{flag}: {files[flag]} is a file, but {other_flag} {other} would lie inside it")


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(
        prog="lookreach",
        description="Neural-dynamic robot control that learns to look, then learns to reach.",
    )
    parser.add_argument("--version", action="version", version=f"lookreach {__version__}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    for name in COMMAND_MODULES:
        if importlib.util.find_spec(name) is None:
            continue
        importlib.import_module(name).register(sub)
    return parser


def main(argv: list[str] | None = None) -> int:
    from lookreach.runtime import limit_threads

    limit_threads()
    parser = build_parser()
    args = parser.parse_args(argv)
    if not getattr(args, "func", None):
        parser.print_help()
        return 2
    try:
        return int(args.func(args) or 0)
    except CliError as err:
        parser.exit(2, f"lookreach: error: {err}\n")
    except KeyboardInterrupt:
        return 130


if __name__ == "__main__":
    # Run through the imported module, so that commands raising ``lookreach.cli.CliError`` raise this same class.
    from lookreach.cli import main as _main

    sys.exit(_main())
