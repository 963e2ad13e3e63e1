"""``lookreach run``: start a body and a brain process, supervise them, stop both together.

If either process dies, the other is stopped and ``run`` exits non-zero, naming the one that died. Ctrl-C (SIGINT) or
SIGTERM stops both cleanly: each child gets one SIGINT (its clean-stop signal), then SIGTERM, then SIGKILL if it does
not exit in time. The children run in their own session so a terminal's Ctrl-C reaches them once, through us; and on
Linux they get SIGTERM should the launcher itself be killed, so no orphan keeps the ports.
"""

from __future__ import annotations

import ctypes
import logging
import signal
import subprocess
import sys
import time
from dataclasses import dataclass, field

from bridge.session import DEFAULT_BODY_ENDPOINT, DEFAULT_BRAIN_ENDPOINT

log = logging.getLogger("lookreach.bridge.launcher")


# Not ``python -m lookreach.cli``: run as __main__, that module would be a second copy of lookreach.cli, and a CliError
# raised by a command (imported from lookreach.cli) would escape main()'s handler as a traceback.
ENTRY = ["-c", "import sys; from lookreach.cli import main; sys.exit(main(sys.argv[1:]))"]


@dataclass(frozen=True)
class LaunchConfig:
    ns: str = "caren"
    mode: str = "lockstep"
    body_endpoint: str = DEFAULT_BODY_ENDPOINT
    brain_endpoint: str = DEFAULT_BRAIN_ENDPOINT
    scene: str = "three"
    seed: int = 0
    steps: int | None = None
    duration: float | None = None
    body_factory: str | None = None
    controller: str = "dnf"  # as `lookreach run --controller`
    options: tuple[str, ...] = ()
    telemetry_every: int = 1
    log_level: str = "INFO"
    python: str = field(default_factory=lambda: sys.executable)
    stop_timeout: float = 5.0

    @classmethod
    def from_args(cls, args) -> LaunchConfig:
        return cls(
            ns=args.ns,
            mode=args.mode,
            body_endpoint=args.body_endpoint or DEFAULT_BODY_ENDPOINT,
            brain_endpoint=args.brain_endpoint or DEFAULT_BRAIN_ENDPOINT,
            scene=args.scene,
            seed=args.seed,
            steps=args.steps,
            duration=args.duration,
            body_factory=args.body_factory,
            controller=args.controller,
            options=tuple(args.option),
            telemetry_every=args.telemetry_every,
            log_level=args.log_level,
        )

    def body_command(self) -> list[str]:
        cmd = [self.python, *ENTRY, "body", "--ns", self.ns, "--mode", self.mode]
        cmd += ["--listen", self.body_endpoint, "--scene", self.scene, "--seed", str(self.seed)]
        cmd += ["--log-level", self.log_level]
        if self.steps is not None:
            cmd += ["--steps", str(self.steps)]
        if self.duration is not None:
            cmd += ["--duration", str(self.duration)]
        if self.body_factory:
            cmd += ["--body-factory", self.body_factory]
        return cmd

    def brain_command(self) -> list[str]:
        cmd = [self.python, *ENTRY, "brain", "--ns", self.ns, "--mode", self.mode]
        cmd += ["--listen", self.brain_endpoint, "--connect", self.body_endpoint, "--controller", self.controller]
        cmd += ["--seed", str(self.seed), "--telemetry-every", str(self.telemetry_every), "--log-level", self.log_level]
        for opt in self.options:
            cmd += ["--option", opt]
        return cmd


def _die_with_parent() -> None:
    """In the child before exec: new session, and SIGTERM when the launcher dies (Linux prctl PR_SET_PDEATHSIG)."""
    try:
        ctypes.CDLL("libc.so.6", use_errno=True).prctl(1, signal.SIGTERM)
    except OSError:  # not Linux: the launcher's own handlers still stop the children on a normal exit
        pass


def _stop(procs: dict[str, subprocess.Popen], timeout: float) -> None:
    for name, proc in procs.items():
        if proc.poll() is None:
            log.info("stopping %s (pid %d)", name, proc.pid)
            proc.send_signal(signal.SIGINT)
    for sig in (signal.SIGTERM, signal.SIGKILL):
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline and any(p.poll() is None for p in procs.values()):
            time.sleep(0.05)
        alive = [(n, p) for n, p in procs.items() if p.poll() is None]
        if not alive:
            return
        for name, proc in alive:
            log.warning("%s (pid %d) did not stop, sending %s", name, proc.pid, sig.name)
            proc.send_signal(sig)


def launch(config: LaunchConfig) -> int:
    """Run both processes until one ends; 0 if the run ended as asked (steps/duration reached or Ctrl-C), else 1."""
    stop_requested = False

    def on_signal(signum, _frame):
        nonlocal stop_requested
        stop_requested = True

    old = {s: signal.signal(s, on_signal) for s in (signal.SIGINT, signal.SIGTERM)}
    procs: dict[str, subprocess.Popen] = {}
    try:
        procs["body"] = subprocess.Popen(config.body_command(), start_new_session=True, preexec_fn=_die_with_parent)
        procs["brain"] = subprocess.Popen(config.brain_command(), start_new_session=True, preexec_fn=_die_with_parent)
        log.info("body pid %d, brain pid %d (ns %s, %s)", procs["body"].pid, procs["brain"].pid, config.ns, config.mode)
        finite = config.steps is not None or config.duration is not None
        while True:
            if stop_requested:
                log.info("interrupted: stopping body and brain")
                _stop(procs, config.stop_timeout)
                return 0
            for name, proc in procs.items():
                code = proc.poll()
                if code is None:
                    continue
                others = {n: p for n, p in procs.items() if n != name}
                if code == 0 and name == "body" and finite:
                    log.info("body finished its run; stopping the brain")
                    _stop(others, config.stop_timeout)
                    return 0
                print(
                    f"lookreach run: {name} (pid {proc.pid}) exited with status {code}; stopping the other",
                    file=sys.stderr,
                    flush=True,
                )
                _stop(others, config.stop_timeout)
                return 1
            time.sleep(0.05)
    finally:
        _stop(procs, config.stop_timeout)
        for sig, handler in old.items():
            signal.signal(sig, handler)
