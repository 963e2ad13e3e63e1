"""Rigs: one brain and one body, stepped together in one process or as two processes over the bus.

Both rigs expose the same small surface: ``step() -> Telemetry`` (one control period), ``reset()`` (body and brain
state back to the start, the learned maps kept), scene edits, the brain's mode, its declared obstacles, saving its
maps, and the robot's kinematics for ground-truth measurements (the experiment measures with the body's model; the
brain never sees it).
"""

from __future__ import annotations

import json
import queue
import subprocess
import sys
import time
from collections import deque
from pathlib import Path

from body import Body, BodyConfig, Scene, SceneObject
from body.kinematics import Kinematics
from lookreach.interfaces import Telemetry


class RigError(RuntimeError):
    """The rig cannot go on (a process died, the bus stopped answering)."""


class ProcessExited(RigError):
    """One of the rig's processes has ended (what it printed tells why)."""


class InProcessRig:
    """Brain and body in this process, stepped alternately (deterministic for a seed, no bus)."""

    def __init__(self, brain, body_config: BodyConfig | None = None, scene: Scene | None = None):
        self.brain = brain
        self.body = Body(body_config or BodyConfig(), scene=scene or Scene())
        self.kinematics: Kinematics = self.body.kinematics
        self.obs = self.body.reset()

    def step(self) -> Telemetry:
        command, telemetry = self.brain.step(self.obs)
        self.obs = self.body.step(command)
        return telemetry

    def reset(self) -> None:
        """Brain fields back to rest (maps and mode kept) and the body back to its initial posture (scene kept)."""
        self.brain.reset()
        self.obs = self.body.reset()

    def add(self, obj: SceneObject) -> None:
        self.body.scene.add(obj)

    def remove(self, name: str) -> None:
        if name in self.body.scene:
            self.body.scene.remove(name)

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        self.brain.set_mode(mode, cue_hue)

    def set_obstacles(self, obstacles) -> None:
        """Declare obstacles [[x, y, r], ...] [m] to the brain's arm (what the bus's control/brain/obstacles does)."""
        self.brain.set_obstacles(obstacles)

    def save_maps(self, path: Path) -> None:
        self.brain.save_maps(path)

    def close(self) -> None:
        pass

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


REGRANT_AFTER = 1.0  # [s] without telemetry, BusRig sends its last grant again
RETRY_AFTER = 0.2  # [s] before a control request without a reply is sent again


class BusRig:
    """``lookreach body`` and ``lookreach brain`` as two processes in lockstep over a Zenoh session on loopback.

    The rig's own session subscribes to the brain's telemetry (one message per period, in order) and sends the
    experiment's control requests (scene edits, brain mode, maps).

    Reproducible: the body runs gated (``lookreach body --gated``): the rig lets it run ``lead`` periods ahead of the
    telemetry the experiment has read (``control/body/run``, granted again whenever at most half the lead is left), and
    every edit (scene, mode, obstacles, maps, reset) waits until the body is held at its limit, so it takes effect at
    a period fixed by what the experiment read, not by the machine's timing. An edit lands up to ``lead`` + 1 periods
    after the step at which the experiment asked for it, where :class:`InProcessRig` applies it at the next period.
    The default lead of 3 periods keeps that to 4 periods (40 ms): experiments react to events (learn-look moves its
    object at the end of a fixation), and 10 periods of delay changed what the brain saw (learn-look over the bus
    ended at 1.99 deg). A lead of 1 would put the grant's round trip (telemetry to this process, its request back to
    the body) into every period: the body could not start a period before the rig had read the last one. With 2 the
    grant for the next period was on its way while the body stepped, but it still came after the brain's answer in
    about 40 % of the periods (py-spy: 40 % of the body's steps ran in the grant's handler, the body waiting for
    it); with 3 the body has a period in hand and a grant goes out every second period. Measured with
    ``loop.realtime_factor``'s loop, interleaved runs: 1.18-1.28 sim s / wall s with a lead of 1, 1.34-1.46 with 2
    (before the brain's motor latency); later, five rounds of 1500 periods: 2.08-2.30 (median 2.29) with 2,
    2.29-2.67 (median 2.50) with 3.
    """

    def __init__(
        self,
        *,
        ns: str = "caren",
        seed: int = 0,
        brain_options: dict | None = None,
        startup_timeout: float = 60.0,
        step_timeout: float = 20.0,
        lead: int = 3,
    ):
        from bridge.keys import Keys

        if isinstance(lead, bool) or not isinstance(lead, int) or lead < 1:
            raise ValueError(f"lead must be a whole number of periods >= 1, got {lead!r}")
        self.keys = Keys(ns)
        self.step_timeout = step_timeout
        self.lead = lead
        self._dt = BodyConfig().dt  # the period of the body process the rig starts (its default configuration)
        self.procs: dict[str, subprocess.Popen] = {}
        self.session = None
        self.bad_telemetry = 0  # telemetry messages this rig could not decode (skipped)
        self._bad_telemetry_reason = ""
        try:
            self._start(ns, seed, brain_options or {}, startup_timeout)
        except BaseException:
            self.close()  # no process, session or thread of a rig that never started outlives it
            raise

    def _start(self, ns: str, seed: int, brain_options: dict, startup_timeout: float) -> None:
        """Start both processes and this session's subscriber and grant publisher; wait until both nodes answer."""
        from bridge.control import put_publisher
        from bridge.keys import CONTROL_BODY_RUN
        from bridge.launcher import ENTRY
        from bridge.session import SessionConfig, free_port, open_session

        body_ep, brain_ep = f"tcp/127.0.0.1:{free_port()}", f"tcp/127.0.0.1:{free_port()}"
        options = []
        for k, v in brain_options.items():
            options += ["--option", f"{k}={json.dumps(v)}"]
        py = sys.executable
        self.procs["body"] = subprocess.Popen(
            [py, *ENTRY, "body", "--ns", ns, "--mode", "lockstep", "--gated", "--listen", body_ep, "--scene", "empty"],
            stdin=subprocess.DEVNULL,
        )
        self.procs["brain"] = subprocess.Popen(
            [
                py,
                *ENTRY,
                "brain",
                "--ns",
                ns,
                "--mode",
                "lockstep",
                "--listen",
                brain_ep,
                "--connect",
                body_ep,
                "--controller",
                "dnf",
                "--seed",
                str(seed),
                *options,
            ],
            stdin=subprocess.DEVNULL,
        )
        self.session = open_session(SessionConfig(connect=(body_ep, brain_ep)))
        self._telemetry: queue.Queue = queue.Queue()
        self._pending: deque[dict] = deque()  # telemetry received (of the current reset) and not yet returned
        self._received = -1  # body period of the last telemetry received (-1: none since the last reset)
        self._granted = 0  # the body may advance to this period count (control/body/run)
        self._reset_at = 0  # the body's period count at its last reset: its observation k then is period reset_at + k
        self._skip_through = -1  # telemetry of brain steps up to this one is from before the last reset()
        self._sub = self.session.declare_subscriber(self.keys.telemetry, self._on_telemetry)
        self._run_pub = put_publisher(self.session, self.keys.sub(CONTROL_BODY_RUN))  # a lost grant stalls the loop
        self.kinematics = Kinematics(default_intrinsics())
        deadline = time.monotonic() + startup_timeout
        for node in ("body", "brain"):  # both must answer on this session's links before the experiment starts
            while True:
                self._check_alive()
                try:
                    self.control(f"{node}/status", timeout=2.0)
                    break
                except Exception:
                    if time.monotonic() > deadline:
                        raise RigError(f"the {node} did not answer within {startup_timeout} s") from None
                    time.sleep(0.2)
        # The brain's step on observation 0 may have come before this session's subscriber was known to it (the
        # brain publishes telemetry only while someone subscribes): start from a reset, answered for this session.
        self._restart()
        self._grant(self.lead)

    def _on_telemetry(self, sample) -> None:
        from bridge.codecs import decode_telemetry

        try:
            self._telemetry.put(decode_telemetry(sample.payload.to_bytes()))
        except Exception as err:  # skip it, but keep count: a rig that waits in vain says what it got instead
            self.bad_telemetry += 1
            self._bad_telemetry_reason = f"{type(err).__name__}: {str(err)[:200]}"

    def _check_alive(self) -> None:
        for name, proc in self.procs.items():
            if proc.poll() is not None:
                raise ProcessExited(f"the {name} process exited with status {proc.returncode}")

    def control(self, what: str, payload: dict | None = None, timeout: float = 10.0, attempts: int = 3) -> dict:
        """A control request, sent at once (reads; the rig's edit methods first wait for the held body); a request
        that got no reply (a busy machine) is sent again, an error reply is not."""
        from bridge.control import ControlError, request

        for attempt in range(attempts):
            try:
                return request(self.session, self.keys.sub(f"control/{what}"), payload, timeout=timeout)
            except ControlError as err:
                if not str(err).startswith("no reply") or attempt == attempts - 1:
                    raise
                self._check_alive()
                time.sleep(RETRY_AFTER)  # "no reply" also comes at once when no queryable is known (yet) for the key
        raise AssertionError("unreachable")

    # ---- gating ------------------------------------------------------------------------------------------------------

    def _grant(self, until: int) -> None:
        # A put, not a query: the rig goes on at once (a query's round trip every other period held the rig, and
        # then the body, up). Nothing depends on when it lands: edits wait until the body is held at ``until``.
        self._run_pub.put(json.dumps({"until": until}))
        self._granted = until

    def _receive(self) -> dict:
        """The next telemetry of the current reset from the bus (older telemetry is dropped). While none comes, the
        last grant is sent again every ``REGRANT_AFTER`` seconds (a put has no reply: if one was lost, the body
        would wait for it for ever; a grant repeated changes nothing)."""
        waited = 0.0
        while True:
            wait = min(REGRANT_AFTER, self.step_timeout - waited)
            try:
                doc = self._telemetry.get(timeout=wait)
            except queue.Empty:
                self._check_alive()
                waited += wait
                if waited >= self.step_timeout:
                    got = ""
                    if self.bad_telemetry:
                        got = (
                            f" ({self.bad_telemetry} telemetry messages could not be decoded, the last: "
                            f"{self._bad_telemetry_reason})"
                        )
                    raise RigError(f"no telemetry for {self.step_timeout} s{got}") from None
                if self._granted:
                    self._grant(self._granted)
                continue
            if int(doc.get("step", self._skip_through + 1)) > self._skip_through:
                self._received = self._period(doc)
                return doc

    def _period(self, doc: dict) -> int:
        """The body's period count at the observation a telemetry message answered (time restarts at each reset)."""
        return self._reset_at + round(float(doc["time"]) / self._dt)

    def _wait_held(self) -> None:
        """Until the telemetry of the body's last granted period has come: the body is held there and the brain has
        answered it, so nothing moves until the next grant."""
        while self._received < self._granted:
            self._pending.append(self._receive())

    def _edit(self, what: str, payload: dict | None = None) -> dict:
        self._wait_held()
        return self.control(what, payload)

    # ---- the rig's surface -------------------------------------------------------------------------------------------

    def reset(self) -> None:
        """At the held body: ``control/brain/reset`` (fields to rest, maps and mode kept), then ``control/body/reset``
        (initial posture, scene kept). The telemetry from before is dropped, also what is still on its way, so the
        next :meth:`step` returns the reset brain's step on the reset body's first observation."""
        self._wait_held()
        self._restart()

    def _restart(self) -> None:
        reply = self.control("brain/reset")
        self._skip_through = int(reply["steps"])
        body = self.control("body/reset")
        self._reset_at = int(body["steps"])
        self._pending.clear()
        self._received = -1

    def step(self) -> Telemetry:
        doc = self._pending.popleft() if self._pending else self._receive()
        period = self._period(doc)
        if period + self.lead // 2 >= self._granted:
            self._grant(period + self.lead)
        nan = float("nan")
        return Telemetry(
            time=float(doc["time"]),
            nodes={k: (nan if v is None else float(v)) for k, v in doc.get("nodes", {}).items()},
            peaks={k: tuple(nan if x is None else float(x) for x in v) for k, v in doc.get("peaks", {}).items()},
            gates={k: (nan if v is None else float(v)) for k, v in doc.get("gates", {}).items()},
            counters={k: int(v) for k, v in doc.get("counters", {}).items()},
        )

    def add(self, obj: SceneObject) -> None:
        self._edit("scene/add", {"object": obj.to_dict()})

    def remove(self, name: str) -> None:
        """Remove ``name`` if it is on the table (asked first: a removal of what is not there would be a refused
        request, logged and counted in the body's diagnostics)."""
        present = {o.get("name") for o in self.control("scene/list").get("objects", [])}
        if name in present:
            self._edit("scene/remove", {"name": name})

    def set_mode(self, mode: str, cue_hue: float | None = None) -> None:
        self._edit("brain/mode", {"mode": mode, "cue_hue": cue_hue})

    def set_obstacles(self, obstacles) -> None:
        """Declare obstacles [[x, y, r], ...] [m] to the brain's arm (``control/brain/obstacles``)."""
        self._edit("brain/obstacles", {"obstacles": [[float(v) for v in o] for o in obstacles]})

    def save_maps(self, path: Path) -> None:
        self._edit("brain/maps/save", {"path": str(Path(path).resolve())})

    def close(self) -> None:
        try:
            self._sub.undeclare()
        except Exception:
            pass
        if self.session is not None:
            self.session.close()
        for proc in self.procs.values():
            if proc.poll() is None:
                proc.terminate()
        for proc in self.procs.values():
            try:
                proc.wait(timeout=10)
            except subprocess.TimeoutExpired:
                proc.kill()
                proc.wait()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def default_intrinsics():
    from body.camera import intrinsics_for

    cfg = BodyConfig()
    return intrinsics_for(cfg.image_width, cfg.image_height, cfg.hfov_deg)
