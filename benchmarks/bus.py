"""Bus figures: image latency body -> brain, and one lockstep control period over the bus.

Both run the bridge's own code paths over a real Zenoh session on loopback, between two processes; each has a
same-run baseline without the bus, so what the transport costs is visible:

* ``bus.image.latency``: a 320x240 rgb8 frame from "encode + put" in this process to "decoded" in a brain-side process
  (RingChannel(1) subscriber + decoding thread, as in BrainNode in real time); one frame at a time, so nothing queues.
  Baseline: the same CDR encode + decode in one process (serialisation alone).
* ``bus.lockstep.period``: a BodyNode in this process (with a trivial body: a constant camera image, integrated
  joints) against a ``lookreach brain --controller idle`` process; one period = publish the observation (camera_info,
  image, pose, joint_states, clock), wait for both commands, step. Baseline: the same loop in one process - body step,
  every message encoded and decoded, controller step - without the bus.
* ``bus.roundtrip`` / ``bus.roundtrip.image``: the floor under both, raw Zenoh ping-pong between two Python
  processes with the bridge's session configuration (8 bytes there and back; a 320x240x3 payload there, 8 bytes
  back), no codec and no controller.
"""

from __future__ import annotations

import os
import subprocess
import sys
import threading
import time

import numpy as np

from benchmarks.timing import Figure, sample
from lookreach.interfaces import CameraIntrinsics, Command, Observation

WIDTH, HEIGHT = 320, 240
ENTRY = ["-c", "import sys; from lookreach.cli import main; sys.exit(main(sys.argv[1:]))"]


class TrivialBody:
    """A body that costs (almost) nothing, so the lockstep figure is the bus: integrates velocities, fixed image."""

    class config:  # noqa: N801 - mimics BodyConfig's dt attribute
        dt = 0.01

    def __init__(self) -> None:
        self.intrinsics = CameraIntrinsics(WIDTH, HEIGHT, 277.0, 277.0, WIDTH / 2 - 0.5, HEIGHT / 2 - 0.5)
        rng = np.random.default_rng(0)
        self.image = rng.integers(0, 256, (HEIGHT, WIDTH, 3), dtype=np.uint8)
        self.scene = None
        self.rejected: dict[str, int] = {}
        self.reset()

    def reset(self) -> Observation:
        self.steps = 0
        self.head = np.zeros(2)
        self.hand = np.array([0.5, 0.0, 0.1])
        return self._obs()

    def step(self, command: Command, dt: float) -> Observation:
        self.steps += 1
        self.head = self.head + command.head_velocity * dt
        self.hand = self.hand + command.hand_velocity * dt
        return self._obs()

    def _obs(self) -> Observation:
        return Observation(self.steps * 0.01, self.image, self.intrinsics, self.head, np.zeros(7), self.hand)


def _child_env() -> dict:
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    env = dict(os.environ)
    env["PYTHONPATH"] = os.pathsep.join(filter(None, [root, env.get("PYTHONPATH", "")]))
    return env


# ---- image latency -------------------------------------------------------------------------------------------------


def image_echo(connect: str) -> None:
    """Brain side of the latency figure: decode each frame as BrainNode does, answer with the time it was done."""
    import zenoh

    from bridge import codecs, keys
    from bridge.session import SessionConfig, open_session

    intr = TrivialBody().intrinsics
    with open_session(SessionConfig(connect=(connect,))) as session:
        ack = session.declare_publisher("bench/bus/ack", priority=zenoh.Priority.REAL_TIME, express=True)
        sub = session.declare_subscriber("bench/bus/" + keys.IMAGE.suffix, zenoh.handlers.RingChannel(1))
        stop = session.declare_subscriber("bench/bus/stop", zenoh.handlers.RingChannel(1))
        token = session.liveliness().declare_token("bench/bus/echo")  # held: dropping it undeclares it

        def loop() -> None:
            for smp in sub:
                stamp, _ = codecs.decode_image(smp.payload.to_bytes(), intr)
                ack.put(stamp.to_bytes(8, "little", signed=True) + time.monotonic_ns().to_bytes(8, "little"))

        threading.Thread(target=loop, daemon=True).start()
        stop.recv()
        sub.undeclare()
        token.undeclare()


def _reap(child: subprocess.Popen) -> None:
    """Wait for a bench child that was told to stop; kill it if it does not."""
    try:
        child.wait(5)
    except subprocess.TimeoutExpired:
        child.kill()
        child.wait()


def _express(session, key: str):
    """A publisher for the round-trip figure: real-time priority, express, blocking (nothing dropped)."""
    import zenoh

    return session.declare_publisher(
        key, priority=zenoh.Priority.REAL_TIME, express=True, congestion_control=zenoh.CongestionControl.BLOCK
    )


def _wait_for_token(session, key: str, timeout: float) -> None:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if any(r.ok is not None for r in session.liveliness().get(key, timeout=0.5)):
            return
        time.sleep(0.05)
    raise RuntimeError(f"no {key} within {timeout} s")


def image_latency(n: int) -> Figure:
    import zenoh

    from bridge import codecs, keys
    from bridge.session import SessionConfig, free_port, open_session, publisher_options

    body = TrivialBody()
    port = free_port()
    endpoint = f"tcp/127.0.0.1:{port}"
    child = subprocess.Popen(
        [sys.executable, "-c", f"from benchmarks.bus import image_echo; image_echo({endpoint!r})"], env=_child_env()
    )
    acks: list[tuple[int, int]] = []
    got = threading.Event()

    def on_ack(sample) -> None:
        raw = sample.payload.to_bytes()
        acks.append((int.from_bytes(raw[:8], "little", signed=True), int.from_bytes(raw[8:], "little")))
        got.set()

    try:
        with open_session(SessionConfig(listen=(endpoint,))) as session:
            session.declare_subscriber("bench/bus/ack", zenoh.handlers.Callback(on_ack, indirect=False))
            pub = session.declare_publisher("bench/bus/" + keys.IMAGE.suffix, **publisher_options(keys.IMAGE, False))
            _wait_for_token(session, "bench/bus/echo", 30)
            time.sleep(0.2)
            lat = []
            for i in range(n + 20):
                got.clear()
                t0 = time.monotonic_ns()
                pub.put(codecs.encode_image(i, body.image))
                if not got.wait(2.0):
                    continue  # a dropped frame (latest-only): not a latency sample
                stamp, t1 = acks[-1]
                if stamp == i and i >= 20:
                    lat.append((t1 - t0) * 1e-6)
            session.put("bench/bus/stop", b"")
            time.sleep(0.1)
    finally:
        _reap(child)
    data = bytes(codecs.encode_image(0, body.image))

    def serialise_only() -> None:
        codecs.decode_image(codecs.encode_image(0, body.image), body.intrinsics)

    base = float(np.median(sample(serialise_only, max(200, n // 2), 20)) * 1e3)
    t = np.array(lat)
    assert len(data) > WIDTH * HEIGHT * 3
    return Figure(
        median=float(np.median(t)),
        unit="ms",
        n=len(t),
        p99=float(np.percentile(t, 99)),
        target=1.0,
        baseline="CDR encode + decode alone, no bus",
        baseline_median=base,
    )


# ---- round-trip floor ----------------------------------------------------------------------------------------------


def pong(connect: str) -> None:
    """Child of the round-trip figure: answer every ping with its first 8 bytes, from Zenoh's callback thread."""
    import zenoh

    from bridge.session import SessionConfig, open_session

    with open_session(SessionConfig(connect=(connect,))) as session:
        pub = _express(session, "bench/bus/pong")
        session.declare_subscriber(
            "bench/bus/ping", zenoh.handlers.Callback(lambda smp: pub.put(smp.payload.to_bytes()[:8]), indirect=False)
        )
        stop = session.declare_subscriber("bench/bus/stop", zenoh.handlers.RingChannel(1))
        token = session.liveliness().declare_token("bench/bus/pong")
        stop.recv()
        token.undeclare()


def round_trips(n: int) -> dict[str, Figure]:
    """Raw Zenoh ping-pong between two Python processes on loopback with the bridge's session configuration: no
    codec, no controller, one message each way. What any control period over this bus costs at least."""
    import zenoh

    from bridge.session import SessionConfig, free_port, open_session

    endpoint = f"tcp/127.0.0.1:{free_port()}"
    child = subprocess.Popen(
        [sys.executable, "-c", f"from benchmarks.bus import pong; pong({endpoint!r})"], env=_child_env()
    )
    got = threading.Event()
    out: dict[str, Figure] = {}
    try:
        with open_session(SessionConfig(listen=(endpoint,))) as session:
            session.declare_subscriber("bench/bus/pong", zenoh.handlers.Callback(lambda _: got.set(), indirect=False))
            pub = _express(session, "bench/bus/ping")
            _wait_for_token(session, "bench/bus/pong", 30)
            time.sleep(0.2)
            for name, size in (("bus.roundtrip", 8), ("bus.roundtrip.image", WIDTH * HEIGHT * 3)):
                payload = bytes(np.random.default_rng(0).integers(0, 256, size, dtype=np.uint8))
                t = []
                for i in range(n + 20):
                    got.clear()
                    t0 = time.perf_counter_ns()
                    pub.put(payload)
                    if got.wait(2.0) and i >= 20:
                        t.append((time.perf_counter_ns() - t0) * 1e-6)
                arr = np.array(t)
                out[name] = Figure(
                    median=float(np.median(arr)), unit="ms", n=len(arr), p99=float(np.percentile(arr, 99))
                )
            session.put("bench/bus/stop", b"")
            time.sleep(0.1)
    finally:
        _reap(child)
    return out


# ---- lockstep period -----------------------------------------------------------------------------------------------


def lockstep_period(steps: int) -> Figure:
    from bridge import codecs
    from bridge.body_node import BodyNode, BodyNodeConfig
    from bridge.controllers import make_controller
    from bridge.session import SessionConfig, free_port

    body_ep, brain_ep = f"tcp/127.0.0.1:{free_port()}", f"tcp/127.0.0.1:{free_port()}"
    warmup = 100
    brain = subprocess.Popen(
        [
            sys.executable,
            *ENTRY,
            "brain",
            "--mode",
            "lockstep",
            "--controller",
            "idle",
            "--listen",
            brain_ep,
            "--connect",
            body_ep,
            "--log-level",
            "WARNING",
        ],
        env=_child_env(),
    )
    try:
        node = BodyNode(
            TrivialBody(), BodyNodeConfig(mode="lockstep", steps=steps + warmup), SessionConfig(listen=(body_ep,))
        )
        node.record_periods = True
        node.log.setLevel("WARNING")
        node.run()
    finally:
        brain.send_signal(2)
        try:
            brain.wait(10)
        except subprocess.TimeoutExpired:
            brain.kill()
            brain.wait()
    t = np.array(node.period_ns[warmup:]) * 1e-6

    body, ctrl = TrivialBody(), make_controller("idle")
    state = {"obs": body.reset()}

    def in_process_period() -> None:
        obs = state["obs"]
        s = codecs.seconds_to_ns(obs.time)
        _, intr = codecs.decode_camera_info(codecs.encode_camera_info(s, obs.intrinsics))
        _, img = codecs.decode_image(codecs.encode_image(s, obs.image), intr)
        _, pos = codecs.decode_pose(codecs.encode_pose(s, obs.hand_pos))
        js = codecs.decode_joint_state(codecs.encode_joint_state(s, obs.head_q, obs.arm_q, obs.head_q, obs.arm_q))
        codecs.decode_clock(codecs.encode_clock(s))
        cmd, _ = ctrl.step(Observation(s * 1e-9, img, intr, js.head_q, js.arm_q, pos))
        head = codecs.decode_head_command(codecs.encode_head_command(cmd.head_velocity))
        _, hand = codecs.decode_twist(codecs.encode_twist(s, cmd.hand_velocity))
        state["obs"] = body.step(Command(head, hand), 0.01)

    base = float(np.median(sample(in_process_period, max(200, steps // 2), 20)) * 1e3)
    return Figure(
        median=float(np.median(t)),
        unit="ms",
        n=len(t),
        p99=float(np.percentile(t, 99)),
        target=0.5,
        baseline="same loop in one process (CDR encode + decode, no bus)",
        baseline_median=base,
    )


def run(quick: bool = False) -> dict[str, Figure]:
    return {
        "bus.image.latency": image_latency(300 if quick else 2000),
        "bus.lockstep.period": lockstep_period(500 if quick else 3000),
        **round_trips(300 if quick else 2000),
    }
