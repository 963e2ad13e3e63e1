"""Fixtures for the bus tests: real processes over a real Zenoh session on 127.0.0.1, ports chosen per run.

Every process a test starts is registered with the ``procs`` fixture, which ends it (SIGINT, then SIGKILL) when the
test ends, pass or fail. The ``probe`` fixture is an independent Zenoh session in the test process.
"""

from __future__ import annotations

import importlib.util
import os
import signal
import subprocess
import sys
import threading
import time
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path

import pytest

from bridge.launcher import ENTRY

HERE = Path(__file__).resolve().parent
ROOT = HERE.parents[1]
STANDIN = "standin_body:make_body"
SCRIPTED = "scripted_controller:ScriptedController"


def real_body_available() -> bool:
    """The real body.Body once the body package provides it; the kinematic stand-in until then."""
    if os.environ.get("LOOKREACH_TEST_STANDIN_BODY"):
        return False
    try:
        return importlib.util.find_spec("body") is not None and hasattr(importlib.import_module("body"), "Body")
    except Exception:
        return False


def body_factory() -> str | None:
    return None if real_body_available() else STANDIN


def free_port() -> int:
    from bridge.session import free_port as _free

    return _free()


def env() -> dict:
    e = dict(os.environ)
    e["PYTHONPATH"] = os.pathsep.join([str(HERE), str(ROOT), e.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    e["PYTHONUNBUFFERED"] = "1"
    return e


@dataclass
class Proc:
    name: str
    popen: subprocess.Popen
    log_path: Path

    def alive(self) -> bool:
        return self.popen.poll() is None

    def log(self) -> str:
        try:
            return self.log_path.read_text()
        except OSError:
            return ""

    def stop(self, timeout: float = 5.0) -> int:
        if self.alive():
            self.popen.send_signal(signal.SIGINT)
            try:
                return self.popen.wait(timeout)
            except subprocess.TimeoutExpired:
                self.popen.kill()
        return self.popen.wait(timeout)

    def kill(self) -> None:
        if self.alive():
            self.popen.kill()
        self.popen.wait(5)


@dataclass
class Procs:
    tmp: Path
    started: list[Proc] = field(default_factory=list)

    def start(self, name: str, args: list[str]) -> Proc:
        log_path = self.tmp / f"{name}-{len(self.started)}.log"
        f = open(log_path, "w")  # noqa: SIM115 - closed by the OS when the child ends; the test reads it after
        popen = subprocess.Popen(
            [sys.executable, *ENTRY, *args], stdout=f, stderr=subprocess.STDOUT, env=env(), cwd=ROOT
        )
        proc = Proc(name, popen, log_path)
        self.started.append(proc)
        return proc

    def body(
        self, port: int, mode: str = "lockstep", *extra: str, seed: int = 0, ns: str = "caren", standin: bool = False
    ) -> Proc:
        args = ["body", "--ns", ns, "--mode", mode, "--listen", f"tcp/127.0.0.1:{port}", "--seed", str(seed)]
        factory = STANDIN if standin else body_factory()
        if factory:
            args += ["--body-factory", factory]
        return self.start("body", args + list(extra))

    def brain(
        self,
        port: int,
        body_port: int,
        mode: str = "lockstep",
        *extra: str,
        controller: str = SCRIPTED,
        seed: int = 0,
        ns: str = "caren",
    ) -> Proc:
        args = ["brain", "--ns", ns, "--mode", mode, "--listen", f"tcp/127.0.0.1:{port}"]
        args += ["--connect", f"tcp/127.0.0.1:{body_port}", "--controller", controller, "--seed", str(seed)]
        return self.start("brain", args + list(extra))

    def close(self) -> None:
        for proc in self.started:
            try:
                proc.stop(timeout=3.0)
            except Exception:
                proc.kill()


@pytest.fixture
def procs(tmp_path):
    p = Procs(tmp_path)
    try:
        yield p
    finally:
        p.close()


class Probe:
    """An independent Zenoh session of the test: records samples, publishes, queries."""

    def __init__(self, connect: list[int]) -> None:
        from bridge.session import SessionConfig, open_session

        self.session = open_session(SessionConfig(connect=tuple(f"tcp/127.0.0.1:{p}" for p in connect)))
        self._subs: list = []
        self._lock = threading.Lock()

    def record(self, key: str, decode: Callable[[bytes], object] | None = None) -> list[tuple[float, object]]:
        """A list that fills with (monotonic receipt time, decoded payload) for every sample on ``key``."""
        out: list[tuple[float, object]] = []

        def cb(sample) -> None:
            raw = sample.payload.to_bytes()
            try:
                value = decode(raw) if decode else raw
            except Exception as err:  # recorded, so a test can assert there were none
                value = err
            with self._lock:
                out.append((time.monotonic(), value))

        self._subs.append(self.session.declare_subscriber(key, cb))
        return out

    def close(self) -> None:
        for sub in self._subs:
            sub.undeclare()
        self.session.close()


@pytest.fixture
def probe_factory():
    made: list[Probe] = []

    def make(*ports: int) -> Probe:
        p = Probe(list(ports))
        made.append(p)
        return p

    try:
        yield make
    finally:
        for p in made:
            p.close()


def wait_until(pred: Callable[[], bool], timeout: float, what: str, procs: list[Proc] | None = None) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if pred():
            return
        for proc in procs or []:
            if not proc.alive():
                raise AssertionError(f"{proc.name} died while waiting for {what}:\n{proc.log()[-3000:]}")
        time.sleep(0.02)
    logs = "\n".join(f"--- {p.name}:\n{p.log()[-3000:]}" for p in procs or [])
    raise AssertionError(f"timed out after {timeout} s waiting for {what}\n{logs}")


@pytest.fixture(scope="session")
def rosbags_store():
    """rosbags' own type store, used to decode independently of bridge.codecs."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)
