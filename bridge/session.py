"""Zenoh session configuration and QoS: the only module that builds ``zenoh.Config`` objects.

Default: an embedded peer, multicast scouting off, so nothing leaves the machine unless the user gives endpoints.
The body listens on ``tcp/127.0.0.1:7447``, the brain listens on ``:7448`` and connects to the body; gossip scouting
(over the links that exist) lets a third process that connects to either one reach both.
"""

from __future__ import annotations

import json
import random
import socket
from collections import deque
from dataclasses import dataclass

from bridge.keys import Lane, Topic

#: Zenoh's transmission priorities, each with its own queue (transport/link/tx/queue/size).
_QUEUE_LANES = (
    "control",
    "real_time",
    "interactive_high",
    "interactive_low",
    "data_high",
    "data",
    "data_low",
    "background",
)
DEFAULT_BODY_ENDPOINT = "tcp/127.0.0.1:7447"
DEFAULT_BRAIN_ENDPOINT = "tcp/127.0.0.1:7448"


@dataclass(frozen=True)
class SessionConfig:
    """What a node needs to join the bus.

    lease_ms: a peer that stops answering is dropped after this long (Zenoh's default is 10 s; a killed process is
    noticed at once through the closed socket, a frozen or unplugged one only after the lease).
    retry_ms / retry_max_ms: how quickly a node reconnects to a configured endpoint that went away (a restarted body).
    shared_memory: Zenoh's shared-memory transport (its default: messages over 3 kB between processes of one machine
    go through a 16 MB pool in /dev/shm). Off by default: its segments stay in /dev/shm after the processes end
    (1.3 MB per process that sent one, and the pools; a `make test` left 69 MB there). What it saved on this
    machine: ~0.2 ms of `bus.image.latency`, ~0.1 ms of `bus.lockstep.period`, and `loop.realtime_factor` 3.28 /
    3.36 / 3.69 without it against 3.77 / 3.61 / 3.80 with it (three interleaved rounds).
    tx_queue_batches: how many 64 kB batches each priority's transmission queue holds (Zenoh's default is 2, the
    control lane keeps 2). A 320 x 240 rgb8 frame is four batches, so with 2 its put waited for Zenoh's sending
    thread to drain the queue fragment by fragment: in the lockstep loop the body's image put took 269 us (median)
    and its camera_info and joint_state puts 65 us each, against 35 / 33 / 17 us with 8. Measured on this machine,
    clones of the code with 2 and with 8 in alternating rounds: `bus.lockstep.period` 0.89 / 0.94 / 0.87 ms ->
    0.73 / 0.74 / 0.73 ms (p99 1.32 / 1.48 / 1.29 -> 1.23 / 1.25 / 1.24); `loop.realtime_factor` unchanged within
    the noise (3.70-3.89 against 3.72-4.05 over five rounds each: there the brain's step, not the body's put, sets
    the period). A frame that cannot be queued is still dropped under congestion (the image lane's policy); the
    queue now holds up to two.
    """

    listen: tuple[str, ...] = ()
    connect: tuple[str, ...] = ()
    lease_ms: int = 1000
    keep_alive: int = 4
    retry_ms: int = 100
    retry_max_ms: int = 500
    multicast: bool = False
    shared_memory: bool = False
    tx_queue_batches: int = 8

    def __post_init__(self) -> None:
        if isinstance(self.tx_queue_batches, bool) or not 1 <= int(self.tx_queue_batches) <= 16:
            raise ValueError(f"tx_queue_batches must be a whole number in 1..16, got {self.tx_queue_batches!r}")

    def zenoh_config(self):
        import zenoh

        conf = zenoh.Config()
        conf.insert_json5("mode", '"peer"')
        conf.insert_json5("scouting/multicast/enabled", json.dumps(self.multicast))
        conf.insert_json5("listen/endpoints", json.dumps(list(self.listen)))
        conf.insert_json5("connect/endpoints", json.dumps(list(self.connect)))
        # Start even if the other side is not up yet, and keep retrying quickly: either process may start first,
        # and a restarted body must be found again within a fraction of a second.
        conf.insert_json5("connect/exit_on_failure", "false")
        retry = {"period_init_ms": self.retry_ms, "period_max_ms": self.retry_max_ms, "period_increase_factor": 1.5}
        conf.insert_json5("connect/retry", json.dumps(retry))
        conf.insert_json5("transport/link/tx/lease", str(int(self.lease_ms)))
        conf.insert_json5("transport/link/tx/keep_alive", str(int(self.keep_alive)))
        conf.insert_json5("transport/shared_memory/enabled", json.dumps(bool(self.shared_memory)))
        sizes = {lane: 2 if lane == "control" else int(self.tx_queue_batches) for lane in _QUEUE_LANES}
        conf.insert_json5("transport/link/tx/queue/size", json.dumps(sizes))
        return conf


class SessionError(RuntimeError):
    """The Zenoh session could not be opened (an endpoint already in use, an address this machine does not have)."""


def open_session(config: SessionConfig):
    """Open a Zenoh session; the caller closes it (``with`` or ``finally``: an unclosed session can hang exit).
    Raises SessionError naming the endpoints if Zenoh refuses."""
    import zenoh

    try:
        return zenoh.open(config.zenoh_config())
    except zenoh.ZError as err:
        raise SessionError(
            f"cannot open the Zenoh session (listen {list(config.listen)}, connect {list(config.connect)}): {err}"
        ) from None


def publisher_options(topic: Topic, lockstep: bool, flush: bool = True) -> dict:
    """declare_publisher keyword arguments for a topic.

    Commands: real-time priority and express (not batched), so they overtake images on the same link. Images: dropped
    rather than queued when the link is congested (the brain wants the newest frame, not a backlog). In lockstep every
    state message matters for determinism, so state and commands block instead of dropping; in real time a stale
    message is worth less than an undelayed control loop, so they drop.

    Lockstep sends a burst per period (the observation, then the answer) and nothing in between, so the messages of
    one burst travel together: one priority lane for the whole observation (image included, so everything arrives in
    publishing order), and only the publisher with ``flush`` (the last of its burst) is express; the others are
    batched with it into as few writes as the link allows. Each express message sends everything queued before it on
    its lane, so nothing waits for long.
    """
    import zenoh

    cc = zenoh.CongestionControl
    prio = zenoh.Priority
    enc = zenoh.Encoding.APPLICATION_CDR.with_schema(topic.msgtype)
    if lockstep and topic.lane in (Lane.COMMAND, Lane.STATE, Lane.IMAGE):
        return dict(
            encoding=enc,
            priority=prio.REAL_TIME if topic.lane is Lane.COMMAND else prio.INTERACTIVE_HIGH,
            express=flush,
            congestion_control=cc.DROP if topic.lane is Lane.IMAGE else cc.BLOCK,
        )
    if topic.lane is Lane.COMMAND:
        return dict(encoding=enc, priority=prio.REAL_TIME, express=True, congestion_control=cc.DROP)
    if topic.lane is Lane.STATE:
        return dict(encoding=enc, priority=prio.INTERACTIVE_HIGH, express=True, congestion_control=cc.DROP)
    if topic.lane is Lane.IMAGE:
        # camera_info shares the image's priority lane so that it arrives before the frame it describes.
        return dict(encoding=enc, priority=prio.DATA_HIGH, express=True, congestion_control=cc.DROP)
    return dict(encoding=enc, priority=prio.DATA_LOW, congestion_control=cc.DROP)


EPHEMERAL_RANGE_FILE = "/proc/sys/net/ipv4/ip_local_port_range"


def _ephemeral_low(default: int = 32768) -> int:
    """The lowest port the kernel hands out as the local port of an outgoing connection."""
    try:
        with open(EPHEMERAL_RANGE_FILE) as fh:
            return int(fh.read().split()[0])
    except (OSError, ValueError, IndexError):
        return default


_recent_ports: deque[int] = deque(maxlen=256)


def free_port(host: str = "127.0.0.1") -> int:
    """A TCP port that is free right now (for tests and for launching several robots on one machine).

    Chosen at random below the kernel's ephemeral range: a port from that range (what binding port 0 gives) can be
    taken as the local end of an outgoing connection - any Zenoh session retrying a connect makes many - between
    this call and the listener binding it ("Address already in use" seen once in a test run beside a demo).
    """
    top = _ephemeral_low()
    rng = random.SystemRandom()
    for _ in range(200):
        port = rng.randrange(max(1024, top - 16384), top)
        if port in _recent_ports:  # callers often take two in a row before binding either
            continue
        if _bindable(host, port) is not None:
            _recent_ports.append(port)
            return port
    port = _bindable(host, 0)  # that range is full: let the kernel choose
    if port is None:
        raise OSError(f"no free TCP port on {host}")
    return port


def _bindable(host: str, port: int) -> int | None:
    """The port a socket bound to (host, port) got (port 0: the kernel's choice), or None if it cannot bind."""
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as s:
        try:
            s.bind((host, port))
        except OSError:
            return None
        return s.getsockname()[1]
