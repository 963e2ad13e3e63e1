"""The brain process: assembles Observations from the body's topics, steps a Controller, publishes its Command.

Lockstep: the brain steps once per observation stamp, when image, joint states and hand pose with that same stamp
have arrived; it answers with the head command (Zenoh attachment = the stamp, see bridge/body_node.py) and then the
TwistStamped (header.stamp = the stamp). If the body repeats an observation it already answered, the brain repeats
the same answer without stepping the controller again, so retransmissions never change the trajectory. The step runs
on Zenoh's receiving thread, in the handler of the message that completed the observation: nothing else arrives
until the answer is out, and handing the observation to another thread costs more than the whole bus hop. A
controller that knows its answer before it sees the observation (``next_command``: the Brain, whose motor output
lags one period) has it sent first and then integrates the observation while the body steps: in lockstep the two
processes then compute side by side, and the run is as deterministic as before (the answer never depends on timing).

Free-running: the brain steps whenever new joint states arrive, with the newest image and hand pose (each at most
``stale_after`` s old): a real robot publishes them at different rates and unsynchronised stamps.

When the body's liveliness token disappears, the brain pauses (drops what it had received, sends nothing); when a
body appears again, it resumes with the controller's state intact (a robot that reboots does not erase what the brain
learnt). A body without our token (a ROS 2 robot behind zenoh-bridge-ros2dds) counts as present while its joint
states keep arriving.
"""

from __future__ import annotations

import math
import threading
import time
from dataclasses import dataclass, replace

import numpy as np

from bridge import codecs, keys
from bridge.body_node import pack_stamp
from bridge.control import ControlError, taking
from bridge.node import Node
from bridge.session import SessionConfig
from lookreach import jsondoc
from lookreach.interfaces import CameraIntrinsics, Command, Controller, InterfaceError, Observation, is_hue

MODES = ("learn", "reach", "idle")
#: ``control/brain/obstacles``: at most this many obstacles, each [x, y, r] with |x|, |y| <= POSITION_LIMIT and
#: 0 < r <= RADIUS_LIMIT [m] (the same hard plausibility bound on positions as the hand pose's).
MAX_OBSTACLES = 16
POSITION_LIMIT = 100.0
RADIUS_LIMIT = 1.0


@dataclass(frozen=True)
class BrainNodeConfig:
    ns: str = keys.DEFAULT_NAMESPACE
    mode: str = "lockstep"
    stale_after: float = 0.5  # s: in real time, older inputs are not used; also how long untokened data keeps "present"
    telemetry_every: int = 1  # publish telemetry every N steps (0: never)
    diagnostics_period: float = 0.5
    steps: int | None = None  # stop after this many controller steps
    duration: float | None = None  # stop after this many wall seconds

    def __post_init__(self) -> None:
        if self.stale_after <= 0 or self.telemetry_every < 0:
            raise ValueError("stale_after must be positive and telemetry_every >= 0")


class BrainNode(Node):
    role = "brain"
    peer_role = "body"

    def __init__(self, controller: Controller, config: BrainNodeConfig, session: SessionConfig, name: str = "") -> None:
        super().__init__(config.ns, session, config.mode, config.diagnostics_period)
        self.controller = controller
        self.controller_name = name or type(controller).__name__
        self.config = config
        self._cond = threading.Condition()
        self._ctrl_lock = threading.RLock()
        self._work_lock = threading.Lock()
        self._intrinsics: CameraIntrinsics | None = None
        self._image: tuple[int, np.ndarray, float] | None = None
        self._joints: tuple[codecs.JointReading, float] | None = None
        self._pose: tuple[int, np.ndarray, float] | None = None
        self._new_joints = False
        self._resend = False
        self._answered: int | None = None  # stamp of the last observation answered
        self._answer: tuple[bytearray, bytearray, bytes] | None = None
        self.steps = 0
        self.controller_errors = 0
        self._failed = False  # the last controller step raised
        self._telemetry_wanted = False  # someone subscribes to the telemetry (a matching listener keeps it)
        self.paused = True
        self._last_data = -math.inf
        self._stall_logged: str | None = None  # the stall last logged, until it ends

    # ---- declarations ------------------------------------------------------------------------------------------------

    def _declare(self) -> None:
        import zenoh

        self.pub_head = self.publisher(keys.HEAD_COMMAND, flush=False)  # in lockstep it rides with the twist
        self.pub_twist = self.publisher(keys.HAND_TWIST)
        self.pub_telemetry = self.publisher(keys.TELEMETRY)
        # Whether anyone subscribes to the telemetry, kept up to date by Zenoh: asking the publisher every step
        # (``matching_status``) waits for the session's state and showed up in the lockstep period's profile.
        self._declared.append(
            self.pub_telemetry.declare_matching_listener(
                zenoh.handlers.Callback(self._on_telemetry_matching, indirect=False)
            )
        )
        self._telemetry_wanted = self.pub_telemetry.matching_status.matching  # after the listener: nothing missed
        self.subscribe(keys.CAMERA_INFO, self._on_camera_info)
        self.subscribe(keys.JOINT_STATES, self._on_joints)
        self.subscribe(keys.HAND_POSE, self._on_pose)
        if self.lockstep:
            # The body sends the next frame only after our answer, so nothing can queue up: handle it on arrival.
            self.subscribe(keys.IMAGE, self._on_image)
        else:
            # Latest-only: frames that arrive while the brain is busy are dropped inside Zenoh, never queued up.
            self._image_sub = self.subscribe(keys.IMAGE, None, handler=zenoh.handlers.RingChannel(1))
            self._image_guard = self.guard(keys.IMAGE, self._on_image)
            self._image_thread = threading.Thread(target=self._image_loop, name="brain-images", daemon=True)
            self._image_thread.start()
        self.serve(keys.CONTROL_BRAIN_MODE, taking(("mode", "cue_hue"), self._ctl_mode))
        self.serve(keys.CONTROL_BRAIN_SAVE, taking(("path",), lambda req: self._ctl_maps(req, "save_maps")))
        self.serve(keys.CONTROL_BRAIN_LOAD, taking(("path",), lambda req: self._ctl_maps(req, "load_maps")))
        self.serve(keys.CONTROL_BRAIN_OBSTACLES, taking(("obstacles",), self._ctl_obstacles))
        self.serve(keys.CONTROL_BRAIN_RESET, self._ctl_reset)
        # Last: a client that got an answer here knows every other declaration of this node (a rig that asked the
        # status and then control/brain/reset found no queryable for the reset yet and got no reply).
        self.serve(keys.CONTROL_BRAIN_STATUS, taking((), lambda _req: self._status_doc()))

    def _on_telemetry_matching(self, status) -> None:
        self._telemetry_wanted = bool(status.matching)

    def _image_loop(self) -> None:
        # Iteration ends when the subscriber is undeclared at shutdown.
        for sample in self._image_sub:
            self._image_guard(sample)

    # ---- inputs ------------------------------------------------------------------------------------------------------

    def _on_camera_info(self, payload: bytes, _sample) -> None:
        _, intr = codecs.decode_camera_info(payload)
        self._intrinsics = intr

    def _on_image(self, payload: bytes, _sample) -> None:
        stamp, image = codecs.decode_image(payload, self._intrinsics)
        with self._cond:
            self._image = (stamp, image, time.monotonic())
        if self.lockstep:
            self._work()

    def _on_pose(self, payload: bytes, _sample) -> None:
        stamp, pos = codecs.decode_pose(payload)
        with self._cond:
            self._pose = (stamp, pos, time.monotonic())
        if self.lockstep:
            self._work()

    def _on_joints(self, payload: bytes, _sample) -> None:
        reading = codecs.decode_joint_state(payload)
        now = time.monotonic()
        with self._cond:
            self._joints = (reading, now)
            self._last_data = now
            if self.lockstep and reading.stamp_ns == self._answered:
                self._resend = True
            self._new_joints = True
            if not self.lockstep:
                self._cond.notify_all()
        if self.lockstep:
            self._work()

    def _on_peer(self, present: bool) -> None:
        with self._cond:
            # Either way the next body is a new incarnation: what the old one sent must not be mixed into its data.
            self._joints = self._pose = self._image = None
            self._answered = self._answer = None
            self._new_joints = self._resend = False
            self._cond.notify_all()

    def _wake(self) -> None:
        with self._cond:
            self._cond.notify_all()

    def body_present(self, now: float) -> bool:
        if self._peer_seen:
            return self.peer_present
        return now - self._last_data <= self.config.stale_after

    # ---- main loop ---------------------------------------------------------------------------------------------------

    def _loop(self) -> int:
        # In lockstep the receiving thread does the steps (see _work); this loop then only follows presence, catches
        # an observation that completed while paused, and ends the run.
        start = time.monotonic()
        while not self.stopping.is_set():
            if self._steps_done():
                break
            if self.config.duration is not None and time.monotonic() - start >= self.config.duration:
                break
            with self._cond:
                self._cond.wait_for(self._wait_over, timeout=0.1)
            self._work()
        return 0

    def _wait_over(self) -> bool:
        if self.lockstep:  # the receiving thread steps; this loop looks again every 0.1 s or when woken
            return self.stopping.is_set() or self._steps_done()
        return self._has_work() or self._steps_done()

    def _steps_done(self) -> bool:
        return self.config.steps is not None and self.steps >= self.config.steps

    def _work(self) -> None:
        """Step the controller (or repeat an answer) if an observation is ready; any thread, one at a time."""
        with self._work_lock:  # a repeat arriving mid-step must see the stamp answered, as on a single thread
            self._work_locked()

    def _work_locked(self) -> None:
        with self._cond:
            present = self.body_present(time.monotonic())
            self._set_paused(not present)
            if self.stopping.is_set() or self.paused or self._steps_done() or not self._has_work():
                return
            if self._resend:
                self._resend = False
                answer = self._answer
                inputs = None
            else:
                answer = None
                inputs = self._take_inputs()
        if answer is not None:
            self._send(*answer)
        elif inputs is not None:
            self._step(*inputs)
            if self._steps_done():
                self._wake()

    def _set_paused(self, paused: bool) -> None:
        if paused != self.paused:
            self.paused = paused
            self.log.info("%s", "body absent: pausing" if paused else "body present: running")

    def _has_work(self) -> bool:
        if self.stopping.is_set() or self._resend:
            return True
        if not self._new_joints or self._joints is None or self._pose is None or self._image is None:
            return False
        if self.lockstep:
            stamp = self._joints[0].stamp_ns
            return stamp != self._answered and self._pose[0] == stamp and self._image[0] == stamp
        return True

    def _take_inputs(self):
        """Under the lock: the parts of one observation, or None if they are not usable."""
        self._new_joints = False
        (reading, _), (_, pos, pose_at), (_, image, img_at) = self._joints, self._pose, self._image
        intr = self._intrinsics
        if intr is None:
            return None
        if image.shape[:2] != (intr.height, intr.width):
            self.rejections.add(
                keys.IMAGE.suffix,
                "wrong_size",
                f"image {image.shape[1]}x{image.shape[0]} but camera_info {intr.width}x{intr.height}",
            )
            self._image = None
            return None
        if not self.lockstep:
            now = time.monotonic()
            if now - pose_at > self.config.stale_after or now - img_at > self.config.stale_after:
                return None
        return reading, pos, image, intr

    def _step(self, reading: codecs.JointReading, pos: np.ndarray, image: np.ndarray, intr: CameraIntrinsics) -> None:
        stamp = reading.stamp_ns
        try:
            obs = Observation(stamp * 1e-9, image, intr, reading.head_q, reading.arm_q, pos)
        except InterfaceError as err:  # e.g. a frame from before a camera_info change
            self.rejections.add("observation", "inconsistent", str(err))
            return
        with self._ctrl_lock:
            # A controller with latency knows its answer before it sees the observation: send it, then integrate
            # the observation while the body steps (brain.controller.BrainConfig.latency). After a failed step the
            # answer is zero instead: the command it had queued is no safer than its failure.
            early = None if self._failed else getattr(self.controller, "next_command", None)
            if early is not None:
                self._answer_with(stamp, early)
            try:
                command, telemetry = self.controller.step(obs)
                command = Command(command.head_velocity, command.hand_velocity)  # re-validates a custom Command
                self._failed = False
            except Exception as err:
                # A controller bug must not leave the robot running on its last command: answer with zero.
                self.controller_errors += 1
                if self.controller_errors == 1:  # the traceback once; then the rate-limited count
                    self.log.exception("controller step failed at t=%.3f", obs.time)
                self.rejections.add("controller", "error", repr(err))
                command, telemetry = Command.zero(), None
                self._failed = True
        if early is None:
            self._answer_with(stamp, command)
        self.steps += 1
        every = self.config.telemetry_every
        # Encoding telemetry costs as much as the rest of a step's messages: skip it while nobody subscribes.
        if telemetry is not None and every and self.steps % every == 0 and self._telemetry_wanted:
            extra = {"step": self.steps, "mode": self.current_mode(), "controller": self.controller_name}
            self.pub_telemetry.put(codecs.encode_telemetry(telemetry, stamp, extra))

    def _answer_with(self, stamp: int, command: Command) -> None:
        head = codecs.encode_head_command(command.head_velocity)
        twist = codecs.encode_twist(stamp, command.hand_velocity)
        tag = pack_stamp(stamp)
        with self._cond:
            self._answered, self._answer = stamp, (head, twist, tag)
        self._send(head, twist, tag)

    def _send(self, head: bytearray, twist: bytearray, tag: bytes) -> None:
        # Head first: the twist completes the answer, and both travel in the same real-time lane, in order.
        self.pub_head.put(head, attachment=tag)
        self.pub_twist.put(twist)

    def _before_close(self) -> None:
        # Leave the robot still: a free-running body would stop after its timeout anyway, this is immediate.
        try:
            self.pub_head.put(codecs.encode_head_command(np.zeros(2)))
            self.pub_twist.put(codecs.encode_twist(self._answered or 0, np.zeros(3)))
        except Exception:  # publishers may not exist if declaring failed
            pass

    def stamp_ns(self) -> int:
        return self._answered or 0

    # ---- experiment control --------------------------------------------------------------------------------------

    def current_mode(self) -> str | None:
        mode = getattr(self.controller, "mode", None)
        if callable(mode):
            mode = mode()
        return mode if isinstance(mode, str) else None

    def controller_stalled(self) -> str | None:
        """The controller's own account of a task that does not end (the Brain's ``stalled``: a learning act past
        its time), or None; a controller without one, or whose account fails, has none."""
        try:
            with self._ctrl_lock:  # not halfway through a step or a control request
                stalled = getattr(self.controller, "stalled", None)
                if callable(stalled):
                    stalled = stalled()
        except Exception:
            self.log.debug("controller's stalled() failed", exc_info=True)
            return None
        return stalled[:300] if isinstance(stalled, str) and stalled else None  # a message, not a document

    def _status(self) -> dict[str, object]:
        return {
            "steps": self.steps,
            "paused": str(self.paused).lower(),
            "controller": self.controller_name,
            "controller_mode": self.current_mode() or "",
            "controller_errors": self.controller_errors,
            "stalled": self.controller_stalled() or "",
        }

    def diagnostics(self) -> codecs.Status:
        """The node's status; a stalled task raises it to WARN with the controller's words as the message. A stall is
        logged when it begins (or its words change: another act) and when it ends."""
        status = super().diagnostics()
        stalled = status.values.get("stalled") or None
        if stalled != self._stall_logged:
            if stalled:
                self.log.warning("controller stalled: %s", stalled)
            else:
                self.log.info("controller no longer stalled")
            self._stall_logged = stalled
        if stalled:
            message = stalled if status.level == 0 else f"{stalled}; {status.message}"
            status = replace(status, level=max(status.level, 1), message=message)
        return status

    def _status_doc(self) -> dict:
        return {
            "mode": self.mode,
            "controller": self.controller_name,
            "controller_mode": self.current_mode(),
            "steps": self.steps,
            "paused": self.paused,
            "stalled": self.controller_stalled(),
            "body_present": self.body_present(time.monotonic()),
            "rejected": self.rejections.counts(),
        }

    def _hook(self, name: str):
        hook = getattr(self.controller, name, None)
        if not callable(hook):
            raise ControlError(f"controller {self.controller_name!r} does not support {name}()")
        return hook

    def _ctl_mode(self, req: dict) -> dict:
        if "mode" not in req:  # a query without a mode reads the current one
            return {"mode": self.current_mode()}
        mode = req["mode"]
        allowed = tuple(getattr(self.controller, "modes", MODES))
        if mode not in allowed:
            raise ControlError(f"mode must be one of {allowed}, got {mode!r}")
        hook = self._hook("set_mode")
        with self._ctrl_lock:
            if "cue_hue" in req:  # a colour to look for [deg], for controllers that take one
                cue = req["cue_hue"]
                if cue is not None and not is_hue(cue):
                    raise ControlError(f"'cue_hue' must be a hue in 0..360 deg or null, got {jsondoc.shorten(cue)}")
                hook(mode, cue)
            else:
                hook(mode)
        self.log.info("mode -> %s", mode)
        return {"mode": self.current_mode() or mode}

    def _ctl_maps(self, req: dict, hook_name: str) -> dict:
        path = req.get("path")
        if not isinstance(path, str) or not path:
            raise ControlError("'path' (a file path on the brain's machine) is required")
        hook = self._hook(hook_name)
        with self._ctrl_lock:
            try:
                result = hook(path)
            except (ValueError, OSError) as err:  # MapsError (a ValueError): a bad file; OSError: cannot write
                raise ControlError(f"{hook_name} {path[:200]}: {err}") from None
        out = {"path": path}
        if isinstance(result, dict):
            out["result"] = result
        return out

    def _ctl_reset(self, req: dict) -> dict:
        """The controller's ``reset()`` (the DNF brain: fields back to rest, learned maps and mode kept), between two
        steps: under the work lock no observation is being answered meanwhile. The answer kept for repeats is
        dropped, so a repeated observation is answered by the reset controller, never with a command from before."""
        if req:
            raise ControlError(f"{keys.CONTROL_BRAIN_RESET} takes no fields, got {sorted(req)}")
        hook = self._hook("reset")
        with self._work_lock:
            with self._ctrl_lock:
                hook()
            with self._cond:
                self._answered = self._answer = None
                self._resend = False
            steps = self.steps
        self.log.debug("controller reset after step %d", steps)
        return {"mode": self.current_mode(), "steps": steps}

    def _ctl_obstacles(self, req: dict) -> dict:
        if "obstacles" not in req:  # a query without obstacles reads the current ones
            current = getattr(self.controller, "obstacles", None)
            if current is None:
                raise ControlError(f"controller {self.controller_name!r} does not report its obstacles")
            with self._ctrl_lock:
                current = current() if callable(current) else current
            return {"obstacles": [list(map(float, o)) for o in current]}
        obstacles = parse_obstacles(req["obstacles"])  # all checked before anything changes
        hook = self._hook("set_obstacles")
        with self._ctrl_lock:
            hook(obstacles)
        self.log.info("obstacles -> %s", obstacles)
        return {"obstacles": [list(o) for o in obstacles]}


def parse_obstacles(value) -> list[tuple[float, float, float]]:
    """The ``obstacles`` of a ``control/brain/obstacles`` request: a list of [x, y, r] [m] in the table plane of
    ``base_link``; raises ControlError naming the first problem."""
    if not isinstance(value, list):
        raise ControlError(f"'obstacles' must be a list of [x, y, r], got {type(value).__name__}")
    if len(value) > MAX_OBSTACLES:
        raise ControlError(f"'obstacles': at most {MAX_OBSTACLES} obstacles, got {len(value)}")
    out = []
    for i, ob in enumerate(value):
        if not isinstance(ob, list) or len(ob) != 3:
            raise ControlError(f"'obstacles[{i}]' must be [x, y, r] (3 numbers), got {ob!r}")
        for name, v in zip(("x", "y", "r"), ob, strict=True):
            if not jsondoc.is_finite_number(v):
                raise ControlError(f"'obstacles[{i}]': {name} must be a finite number, got {jsondoc.shorten(v)}")
        x, y, r = map(float, ob)
        if abs(x) > POSITION_LIMIT or abs(y) > POSITION_LIMIT:
            raise ControlError(f"'obstacles[{i}]': position ({x}, {y}) is beyond {POSITION_LIMIT:g} m")
        if not 0.0 < r <= RADIUS_LIMIT:
            raise ControlError(f"'obstacles[{i}]': radius r must be in (0, {RADIUS_LIMIT:g}] m, got {r}")
        out.append((x, y, r))
    return out
