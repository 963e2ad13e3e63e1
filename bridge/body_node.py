"""The body process: steps a Body (simulated, or anything with the same API) and speaks the bus contract.

Per control period it publishes camera_info + image, hand pose, joint states and clock (all stamped with the
sim/robot time of the observation), and it applies the latest head and hand commands.

Lockstep: the body publishes observation k (stamp t_k) and waits until both commands answer it: the TwistStamped with
``header.stamp == t_k`` and the Float64MultiArray head command whose Zenoh attachment carries ``t_k`` (8-byte
little-endian int64 nanoseconds; Float64MultiArray has no header). Only then it advances one period: on Zenoh's
receiving thread, in the handler of the command that completed the answer, so no other thread has to wake up. While
it waits it re-publishes observation k every ``resend_period`` s (the main thread), so a brain that starts late,
restarts, or lost a message picks up where the body is, and the brain answers a repeated stamp with the command it
already sent (deterministic).

Gated lockstep (``gated``, for experiments that must be reproducible): the body also waits for permission. It
advances only while its period count is below the limit ``control/body/run`` last set (0 at the start, so observation 0
is published and answered, and then the body waits); a held body with both answers in hand does not re-publish.
Scene edits and brain requests sent while it is held at the limit take effect at a known period, whatever the
machine's timing (``experiments.rig.BusRig`` grants periods ahead of the experiment and edits only at a limit).

Free-running: the body steps every ``dt`` s of wall time with the newest commands; a command older than
``command_timeout`` (200 ms) counts as absent, so head and arm come to rest when the brain stops or freezes; when the
brain's liveliness token disappears (it crashed or quit), its commands are dropped at once. With no command at all the
body holds still (``Body.hold``: no overshoot, and no null-space drift of the arm).
"""

from __future__ import annotations

import dataclasses
import math
import struct
import threading
import time
from dataclasses import dataclass

import numpy as np

from bridge import codecs, keys
from bridge.codecs import Rejected
from bridge.control import ControlError, taking
from bridge.node import Node
from bridge.session import SessionConfig
from lookreach import jsondoc
from lookreach.interfaces import Command, Observation

STAMP_ATTACHMENT = struct.Struct("<q")
#: control/body/run: the largest period count (every integer up to it is exact in a float; 10 ms periods: ~10^6 years)
MAX_PERIODS = 2**53


def pack_stamp(stamp_ns: int) -> bytes:
    return STAMP_ATTACHMENT.pack(stamp_ns)


def unpack_stamp(attachment) -> int | None:
    """The observation stamp a head command answers, or None for an untagged command (e.g. from a ROS tool)."""
    if attachment is None:
        return None
    raw = attachment.to_bytes()
    if len(raw) != STAMP_ATTACHMENT.size:
        raise Rejected("bad_attachment", f"{len(raw)} bytes, expected an 8-byte stamp")
    return STAMP_ATTACHMENT.unpack(raw)[0]


@dataclass(frozen=True)
class BodyNodeConfig:
    """How the body node runs. ``steps`` / ``duration``: stop after that many periods / wall seconds (None: never)."""

    ns: str = keys.DEFAULT_NAMESPACE
    mode: str = "lockstep"
    dt: float = 0.01
    command_timeout: float = 0.2
    resend_period: float = 0.1
    diagnostics_period: float = 0.5
    steps: int | None = None
    duration: float | None = None
    gated: bool = False  # lockstep: advance only as far as control/body/run allows (none at the start)

    def __post_init__(self) -> None:
        if self.gated and self.mode != "lockstep":
            raise ValueError("a gated body runs in lockstep only")
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"dt must be positive, got {self.dt}")
        if self.command_timeout <= 0 or self.resend_period <= 0:
            raise ValueError("command_timeout and resend_period must be positive")


@dataclass
class _Received:
    stamp: int | None  # the observation stamp the command answers (None: untagged)
    value: np.ndarray
    at: float  # monotonic receipt time


class BodyNode(Node):
    role = "body"
    peer_role = "brain"

    def __init__(self, body, config: BodyNodeConfig, session: SessionConfig) -> None:
        super().__init__(config.ns, session, config.mode, config.diagnostics_period)
        self.body = body
        self.config = config
        self._cond = threading.Condition()
        self._body_lock = threading.RLock()
        self._head: _Received | None = None
        self._twist: _Received | None = None
        self._obs: Observation | None = None
        self._prev: Observation | None = None
        self._stamp = 0
        self._published_at = 0.0  # monotonic time of the last publish (lockstep resends count from it)
        self._period_start: int | None = None
        self.steps = 0
        self._until: int | None = 0 if config.gated else None  # gated: the period count the body may advance to
        self.overruns = 0
        self.stale_stops = 0
        self.resends = 0
        self.period_ns: list[int] = []  # wall duration of each control period (benchmarks read it)
        self.record_periods = False

    # ---- declarations ------------------------------------------------------------------------------------------------

    def _declare(self) -> None:
        # Published in this order; in lockstep the first three ride with joint_states (session.publisher_options).
        self.pub_info = self.publisher(keys.CAMERA_INFO, flush=False)
        self.pub_image = self.publisher(keys.IMAGE, flush=False)
        self.pub_pose = self.publisher(keys.HAND_POSE, flush=False)
        self.pub_joints = self.publisher(keys.JOINT_STATES)
        self.pub_clock = self.publisher(keys.CLOCK)
        self.subscribe(keys.HEAD_COMMAND, self._on_head)
        self.subscribe(keys.HAND_TWIST, self._on_twist)
        self.serve(keys.CONTROL_SCENE_LIST, taking((), self._ctl_list))
        self.serve(keys.CONTROL_SCENE_ADD, self._ctl_add)  # {"object": {...}} or the object's fields themselves
        self.serve(keys.CONTROL_SCENE_MOVE, taking(("name", "x", "y"), self._ctl_move))
        self.serve(keys.CONTROL_SCENE_REMOVE, taking(("name",), self._ctl_remove))
        # The rig's grants: puts, no round trip (or a query, below).
        self.listen(keys.CONTROL_BODY_RUN, self._ctl_run)
        self.serve(keys.CONTROL_BODY_RESET, self._ctl_reset)
        self.serve(keys.CONTROL_BODY_RUN, self._ctl_run)
        # Last: a rig asks the status before anything else, and whoever gets an answer there knows every other
        # declaration of this node already (the grant subscriber, the reset queryable).
        self.serve(keys.CONTROL_BODY_STATUS, taking((), lambda _req: self._status_doc()))

    def _on_head(self, payload: bytes, sample) -> None:
        tag = unpack_stamp(sample.attachment)
        value = codecs.decode_head_command(payload)
        with self._cond:
            self._head = _Received(tag, value, time.monotonic())
            if self.lockstep:
                self._advance_if_answered()

    def _on_twist(self, payload: bytes, sample) -> None:
        stamp, value = codecs.decode_twist(payload)
        with self._cond:
            self._twist = _Received(stamp, value, time.monotonic())
            if self.lockstep:
                self._advance_if_answered()

    def _on_peer(self, present: bool) -> None:
        if not present:
            # The brain is gone: its last commands must not keep the arm moving until the timeout.
            with self._cond:
                self._head = self._twist = None

    def _wake(self) -> None:
        with self._cond:
            self._cond.notify_all()

    # ---- publishing --------------------------------------------------------------------------------------------------

    def publish(self, obs: Observation) -> None:
        stamp = codecs.seconds_to_ns(obs.time)
        self._stamp = stamp
        # Velocities by finite differences: proprioception carries positions only, and a real robot's joint_states
        # has velocities too (they show at a glance whether the arm is at rest).
        if self._prev is not None and obs.time > self._prev.time:
            span = obs.time - self._prev.time
            head_qd = (obs.head_q - self._prev.head_q) / span
            arm_qd = (obs.arm_q - self._prev.arm_q) / span
        else:
            head_qd, arm_qd = np.zeros(2), np.zeros(7)
        self.pub_info.put(codecs.encode_camera_info(stamp, obs.intrinsics))
        self.pub_image.put(codecs.encode_image(stamp, obs.image))
        self.pub_pose.put(codecs.encode_pose(stamp, obs.hand_pos))
        self.pub_joints.put(codecs.encode_joint_state(stamp, obs.head_q, obs.arm_q, head_qd, arm_qd))
        self.pub_clock.put(codecs.encode_clock(stamp))
        self._published_at = time.monotonic()

    def stamp_ns(self) -> int:
        return self._stamp

    # ---- main loops --------------------------------------------------------------------------------------------------

    def _advance(self, command: Command | None) -> Observation:
        """One period with ``command``; None (free-running, no fresh command at all): the body holds still, by its
        ``hold(dt)`` if it has one (body.Body: servos to their stopping point, no IK), else by a zero command."""
        with self._body_lock:
            if command is not None:
                obs = self.body.step(command, dt=self.config.dt)
            elif hasattr(self.body, "hold"):
                obs = self.body.hold(dt=self.config.dt)
            else:
                obs = self.body.step(Command(np.zeros(2), np.zeros(3)), dt=self.config.dt)
        self._prev, self._obs = self._obs, obs
        self.steps += 1
        return obs

    def _loop(self) -> int:
        start = time.monotonic()
        if self.lockstep:
            self._lockstep_loop(start)
        else:
            with self._body_lock:
                self._obs = self.body.reset()
            self.publish(self._obs)
            deadline = start
            while not self.stopping.is_set() and not self._finished(start):
                t0 = time.perf_counter_ns()
                deadline = self._realtime_period(deadline)
                if self.record_periods:
                    self.period_ns.append(time.perf_counter_ns() - t0)
        self.publish_diagnostics()
        return 0

    def _finished(self, start: float) -> bool:
        if self.config.steps is not None and self.steps >= self.config.steps:
            return True
        return self.config.duration is not None and time.monotonic() - start >= self.config.duration

    def _lockstep_loop(self, start: float) -> None:
        """Publish observation 0, then re-publish the current one while no answer comes; the steps happen in
        :meth:`_advance_if_answered` on the receiving thread."""
        with self._cond:
            with self._body_lock:
                self._obs = self.body.reset()
            self.publish(self._obs)
            self._period_start = time.perf_counter_ns()
            while not self.stopping.is_set() and not self._finished(start):
                timeout = self._published_at + self.config.resend_period - time.monotonic()
                if self.config.duration is not None:
                    timeout = min(timeout, start + self.config.duration - time.monotonic())
                if timeout > 0:
                    self._cond.wait(timeout)
                elif self._held():  # nothing was lost: the answer is here, the limit holds the body
                    self._cond.wait(self.config.resend_period)
                elif not self._finished(start):
                    self.resends += 1
                    self.publish(self._obs)
            self._period_start = None  # no step after the end

    def _answered(self) -> bool:
        head, twist, stamp = self._head, self._twist, self._stamp
        return head is not None and twist is not None and head.stamp == stamp and twist.stamp == stamp

    def _at_limit(self) -> bool:
        return self._until is not None and self.steps >= self._until

    def _held(self) -> bool:
        """Under ``_cond``: gated, at the limit, with both answers to the current observation."""
        return self._at_limit() and self._answered()

    def _advance_if_answered(self) -> None:
        """Under ``_cond``, lockstep: step and publish the next observation once both commands answer this one (and,
        gated, while below the limit)."""
        if not self._answered() or self._at_limit():
            return
        head, twist = self._head, self._twist
        if self._period_start is None or self.stopping.is_set():  # not started yet, or over
            return
        if self.config.steps is not None and self.steps >= self.config.steps:
            return
        self.publish(self._advance(Command(head.value, twist.value)))
        if self.record_periods:
            now = time.perf_counter_ns()
            self.period_ns.append(now - self._period_start)
            self._period_start = now
        if self.config.steps is not None and self.steps >= self.config.steps:
            self._cond.notify_all()  # the main loop ends the run

    def _realtime_period(self, deadline: float) -> float:
        now = time.monotonic()
        command = self._fresh_command(now)
        self.publish(self._advance(command))
        deadline += self.config.dt
        delay = deadline - time.monotonic()
        if delay > 0:
            self.stopping.wait(delay)
        elif delay < -self.config.dt:
            # More than a period behind (a slow step or a stall): count it and restart the schedule rather than
            # running a burst of catch-up steps.
            self.overruns += 1
            deadline = time.monotonic()
        return deadline

    def _fresh_command(self, now: float) -> Command | None:
        """The newest head and hand commands not older than ``command_timeout`` (a missing one is zero velocity);
        None when neither is fresh."""
        timeout = self.config.command_timeout
        with self._cond:
            head, twist = self._head, self._twist
            if head is not None and now - head.at > timeout:
                self._head = head = None
                self.stale_stops += 1
            if twist is not None and now - twist.at > timeout:
                self._twist = twist = None
                self.stale_stops += 1
        if head is None and twist is None:
            return None
        return Command(
            head.value if head is not None else np.zeros(2),
            twist.value if twist is not None else np.zeros(3),
        )

    # ---- experiment control --------------------------------------------------------------------------------------

    def _status(self) -> dict[str, object]:
        values: dict[str, object] = {
            "steps": self.steps,
            "time": f"{self._stamp * 1e-9:.6f}",
            "overruns": self.overruns,
            "stale_command_stops": self.stale_stops,
            "resends": self.resends,
        }
        # The body's own counts: commands it rejected (NaN, wrong length) and limits it applied (speed, acceleration,
        # joint and workspace bounds); a body without them (a stand-in) has none.
        for counts in (getattr(self.body, "rejected", None), getattr(self.body, "clamped", None)):
            for reason, count in dict(counts or {}).items():
                values[f"body/{reason}"] = count
        return values

    def _status_doc(self) -> dict:
        return {
            "mode": self.mode,
            "steps": self.steps,
            "until": self._until,
            "time": self._stamp * 1e-9,
            "brain_present": self.peer_present,
            "rejected": self.rejections.counts(),
            "body_rejected": dict(getattr(self.body, "rejected", {}) or {}),
        }

    def _ctl_reset(self, req: dict) -> dict:
        """Simulation only: arm, hand and head back to the initial posture (``Body.reset()``; the scene is kept).

        Lockstep stays consistent: under ``_cond`` no period can run in between, so the commands received so far are
        dropped, the reset observation is published at once (it is the next one the body publishes) and only answers
        to its stamp advance the body; answers to earlier observations still in flight are ignored by their stamp.
        """
        if req:
            raise ControlError(f"{keys.CONTROL_BODY_RESET} takes no fields, got {sorted(req)}")
        with self._cond:
            with self._body_lock:
                obs = self.body.reset()
            self._head = self._twist = None
            self._prev, self._obs = None, obs
            if self.lockstep:
                self.publish(obs)
                if self._period_start is not None:
                    self._period_start = time.perf_counter_ns()
            else:  # free-running: the loop publishes the next period, stepped from the reset state
                self._stamp = codecs.seconds_to_ns(obs.time)
            doc = self._status_doc()
        hand, head = [float(v) for v in obs.hand_pos], [float(v) for v in obs.head_q]
        self.log.debug("body reset: hand %s, head %s", [round(v, 4) for v in hand], [round(v, 4) for v in head])
        return {**doc, "hand": hand, "head": head}

    def _ctl_run(self, req: dict) -> dict:
        """Gated lockstep: let the body advance until its period count reaches ``until`` (an int; null: no limit).

        A limit below the current count holds the body where it is. Replies with the status (``until`` included)."""
        if not self.lockstep:
            raise ControlError(f"{keys.CONTROL_BODY_RUN} needs a lockstep body (this one runs in {self.mode})")
        if set(req) - {"until"} or "until" not in req:
            raise ControlError(f"{keys.CONTROL_BODY_RUN} takes one field 'until', got {sorted(req)}")
        until = req["until"]
        if until is not None and (
            isinstance(until, bool) or not isinstance(until, int) or not 0 <= until <= MAX_PERIODS
        ):
            raise ControlError(
                f"'until' must be a period count in 0..{MAX_PERIODS} or null, got {jsondoc.shorten(until)}"
            )
        with self._cond:
            self._until = until
            self._advance_if_answered()  # the answer to the held observation may be here already
            self._cond.notify_all()
            return self._status_doc()

    def _ctl_list(self, _req: dict) -> dict:
        with self._body_lock:
            return {"objects": [_object_doc(o) for o in _scene_objects(self.body.scene)]}

    def _ctl_add(self, req: dict) -> dict:
        if "object" in req and len(req) > 1:
            extra = sorted(set(req) - {"object"})[0]
            raise ControlError(
                f"unknown field {jsondoc.shorten(extra)} beside 'object' (the object's fields go inside it)"
            )
        fields = req.get("object", req)
        if not isinstance(fields, dict):
            raise ControlError("'object' must be a JSON object of SceneObject fields")
        try:
            obj = _make_scene_object(self.body, fields)
        except (TypeError, ValueError) as err:
            raise ControlError(f"bad object: {err}") from None
        with self._body_lock:
            try:
                name = self.body.scene.add(obj)
            except (TypeError, ValueError, KeyError) as err:
                raise ControlError(str(err)) from None
        return {"name": name}

    def _ctl_move(self, req: dict) -> dict:
        name, x, y = _require(req, "name", str), _require(req, "x", float), _require(req, "y", float)
        with self._body_lock:
            try:
                self.body.scene.move(name, x, y)
            except (KeyError, ValueError) as err:
                raise ControlError(f"cannot move {jsondoc.shorten(name)}: {err}") from None
        return {"name": name, "x": x, "y": y}

    def _ctl_remove(self, req: dict) -> dict:
        name = _require(req, "name", str)
        with self._body_lock:
            try:
                self.body.scene.remove(name)
            except (KeyError, ValueError) as err:
                raise ControlError(f"cannot remove {jsondoc.shorten(name)}: {err}") from None
        return {"name": name}


def _require(req: dict, field: str, kind: type):
    if field not in req:
        raise ControlError(f"missing field {field!r}")
    value = req[field]
    if kind is float:
        if not jsondoc.is_finite_number(value):
            raise ControlError(f"{field!r} must be a finite number")
        return float(value)
    if not isinstance(value, kind):
        raise ControlError(f"{field!r} must be a {kind.__name__}")
    return value


def _scene_objects(scene) -> list:
    objs = scene.objects
    return list(objs.values()) if isinstance(objs, dict) else list(objs)


def _object_doc(obj) -> dict:
    if callable(getattr(obj, "to_dict", None)):
        return _jsonable(obj.to_dict())
    doc = dataclasses.asdict(obj) if dataclasses.is_dataclass(obj) else dict(vars(obj))
    return {k: _jsonable(v) for k, v in doc.items()}


def _jsonable(value):
    if isinstance(value, np.ndarray):
        return value.tolist()
    if isinstance(value, tuple | list):
        return [_jsonable(v) for v in value]
    if isinstance(value, dict):
        return {k: _jsonable(v) for k, v in value.items()}
    if isinstance(value, np.generic):
        return value.item()
    return value


def _make_scene_object(body, fields: dict):
    """A scene object from its JSON fields, validated by the body's own scene code (the scene file format)."""
    cls = getattr(body.scene, "object_type", None)  # stand-in bodies name their object class
    if cls is not None:
        return cls(**fields)
    from body.scene import object_from_dict

    return object_from_dict(fields, "object")
