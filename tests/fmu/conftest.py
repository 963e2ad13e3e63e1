"""Shared fixtures of the FMU tests: both units built once per session into a temporary folder, and helpers to run a
host in its own process."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[2]
HOSTS = ROOT / "fmu" / "hosts.py"
VENV_LIB = Path(sys.prefix) / "lib"


@pytest.fixture(scope="session")
def units(tmp_path_factory) -> dict[int, Path]:
    from fmu.build import build

    out = tmp_path_factory.mktemp("units")
    return {fmi: build(out / f"fmi{fmi}", fmi=fmi).path for fmi in (2, 3)}


@pytest.fixture(scope="session")
def fmu2_discard(tmp_path_factory) -> Path:
    """The FMI 2 unit with pythonfmu's own statuses (``--bad-input discard``), for hosts that abort on fmi2Error."""
    from fmu.build import build

    return build(tmp_path_factory.mktemp("units_discard"), fmi=2, bad_input="discard").path


@pytest.fixture(scope="session")
def fmu2(units) -> Path:
    return units[2]


@pytest.fixture(scope="session")
def fmu3(units) -> Path:
    return units[3]


def host_env(host: str) -> dict[str, str]:
    env = dict(os.environ)
    env.pop("PYTHONPATH", None)  # the unit must bring its own packages
    if host in ("ecos", "faults-ecos"):
        # ecospy's library needs libtbb.so.12, which PyPI's tbb installs into <venv>/lib.
        env["LD_LIBRARY_PATH"] = os.pathsep.join(filter(None, [str(VENV_LIB), env.get("LD_LIBRARY_PATH")]))
    return env


def start_host(host: str, unit: Path, out: Path, *args: str) -> subprocess.Popen:
    """``python -P fmu/hosts.py HOST UNIT OUT ...`` in a scratch folder (-P: the script folder is not on sys.path)."""
    return subprocess.Popen(
        [sys.executable, "-P", str(HOSTS), host, str(unit), str(out), *args],
        cwd=out.parent,
        env=host_env(host),
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )


def finish_host(proc: subprocess.Popen, out: Path, timeout: float = 180) -> tuple[dict, str]:
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    finally:
        if proc.poll() is None:
            proc.kill()
            proc.communicate()
    assert proc.returncode == 0, f"host exited with {proc.returncode}:\n{stderr[-3000:]}"
    return json.loads(out.read_text()), stdout
