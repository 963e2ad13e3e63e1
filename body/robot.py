"""``Body``: the simulated CAREN robot behind the plain-data interface ``Body.step(command, dt) -> Observation``.

One control period (``BodyConfig.dt``) does, in order:

1. read the joint state from the multibody simulation;
2. head: clamp the commanded pan/tilt velocities to the velocity limits and to what keeps the joint references within
   the position limits;
3. arm: advance the hand reference by the commanded hand velocity (clamped to ``max_hand_speed``, and changing by at
   most ``max_hand_accel`` dt a period, so a step in the command is followed as a ramp; the reference stays in
   ``hand_bounds`` and slows down towards its sides within the same limit; while vz = 0 the reference height returns
   to ``hand_height``), and turn the velocity into joint velocities with the velocity IK (``body.ik``: damped least
   squares, null-space posture, limits never exceeded);
4. integrate the joint references and step the Exudyn servos one period (``body.multibody``);
5. forward kinematics (``body.kinematics``) and, if asked, render the camera image (``body.camera``).

Commands come either as :class:`lookreach.interfaces.Command` (already validated) or as raw arrays through
:meth:`Body.step_raw` (what the bus delivers): raw commands with NaN/inf or the wrong length are rejected - the body
then moves with zero velocity for that period, counts the reason in ``Body.rejected`` and logs it. Out-of-limit values
are clamped and counted in ``Body.clamped``. Without a command (e.g. the brain is gone) :meth:`Body.hold` brings
head and arm to rest and keeps them there.
"""

from __future__ import annotations

import logging
import math
from collections import Counter
from dataclasses import dataclass, field

import numpy as np

from body import ik
from body import model as M
from body.camera import Renderer, intrinsics_for
from body.kinematics import Kinematics
from body.multibody import Multibody, ServoConfig
from body.scene import Scene
from body.world import World
from lookreach.interfaces import CameraIntrinsics, Command, Observation

log = logging.getLogger(__name__)

#: Null-space rest posture [deg]: the hand over the workspace centre (0.6, 0, HAND_HEIGHT) pointing down, elbow up and
#: out, every joint at least 24 deg inside its limits (found by the velocity IK from random starts, keeping the
#: solution with the largest limit margin; tests/body/test_ik.py checks what it is).
ARM_REST_DEG = (36.558, -48.462, -93.798, -95.772, 32.907, -38.865, 80.139)


@dataclass(frozen=True)
class BodyConfig:
    """Parameters of the simulated body (SI units; angles in rad unless the name says deg)."""

    dt: float = 0.01  # control period [s]
    image_width: int = 320
    image_height: int = 240
    hfov_deg: float = 60.0  # horizontal field of view
    render: bool = True  # render a camera image every period (else observations repeat the last image)
    hand_height: float = M.HAND_HEIGHT  # hand_tcp height above the table held while vz = 0 [m]
    initial_hand: tuple[float, float] = (0.55, -0.40)  # hand (x, y) at reset: beside the workspace, in view
    initial_head: tuple[float, float] = (0.0, 0.9)  # (pan, tilt) at reset: looking at the workspace
    arm_rest_deg: tuple[float, ...] = ARM_REST_DEG
    max_hand_speed: float = 0.5  # |v| of a hand command is clamped to this [m/s]
    # |dv/dt| of the hand velocity the body follows [m/s^2]: a jump in the command becomes a ramp (0 -> 0.5 m/s in
    # 50 ms), as a real arm's Cartesian servo limits it. The DNF brain's commands stay below ~4.1 m/s^2.
    max_hand_accel: float = 10.0
    max_reference_lead: float = 0.005  # the hand reference stays within this of the hand, in the box (no wind-up) [m]
    height_return_speed: float = 0.10  # speed at which the reference height returns to hand_height [m/s]
    hand_bounds: tuple[tuple[float, float], ...] = ((0.15, 1.05), (-0.55, 0.55), (0.05, 0.60))  # reference box [m]
    servo: ServoConfig = field(default_factory=ServoConfig)
    ik: ik.IKConfig = field(default_factory=ik.IKConfig)

    def __post_init__(self) -> None:
        if not (self.dt > 0 and math.isfinite(self.dt)):
            raise ValueError(f"BodyConfig.dt: must be positive, got {self.dt}")
        for name in ("max_hand_speed", "max_hand_accel"):
            value = getattr(self, name)
            if not (value > 0 and math.isfinite(value)):
                raise ValueError(f"BodyConfig.{name}: must be a positive finite number, got {value}")
        if len(self.arm_rest_deg) != 7:
            raise ValueError(f"BodyConfig.arm_rest_deg: expected 7 angles, got {len(self.arm_rest_deg)}")
        if len(self.initial_hand) != 2 or len(self.initial_head) != 2:
            raise ValueError("BodyConfig.initial_hand / initial_head: expected 2 values each")


def braking_speed(distance: float, accel: float, dt: float) -> float:
    """The highest speed from which a velocity ramped down by ``accel`` dt a period (moving the reference by v dt
    each) stops within ``distance``: the root of v^2 / (2 a) + v dt / 2 = distance."""
    if distance <= 0.0:
        return 0.0
    half = 0.5 * accel * dt
    return math.sqrt(half * half + 2.0 * accel * distance) - half


class Body:
    """The simulated robot: head + arm + camera + the objects on the table (see the module docstring)."""

    def __init__(self, config: BodyConfig | None = None, scene: Scene | None = None) -> None:
        self.config = cfg = config or BodyConfig()
        self.scene = scene if scene is not None else Scene()
        self.intrinsics: CameraIntrinsics = intrinsics_for(cfg.image_width, cfg.image_height, cfg.hfov_deg)
        self.kinematics = Kinematics(self.intrinsics)
        kin = self.kinematics
        self.arm_rest = np.radians(cfg.arm_rest_deg)
        self._lower, self._upper = kin.lower, kin.upper
        self._vmax = kin.velocity_limit
        self._q0 = self._initial_configuration()
        self.multibody = Multibody(
            kin.model,
            self._q0,
            cfg.dt,
            cfg.servo,
            q_rest=kin.full_q(cfg.initial_head, self.arm_rest),
            sensor_frames={"hand": M.HAND_FRAME},
        )
        self.renderer = Renderer(self.intrinsics)
        self.world = World(kin, self.scene)
        self.rejected: Counter[str] = Counter()
        self.clamped: Counter[str] = Counter()
        self._image = np.zeros((cfg.image_height, cfg.image_width, 3), np.uint8)
        self.reset()

    # ---- set-up --------------------------------------------------------------------------------------------------
    def _initial_configuration(self) -> np.ndarray:
        """The reset posture: the velocity IK run kinematically from the rest posture to the initial hand position."""
        cfg, kin = self.config, self.kinematics
        target = np.array([*cfg.initial_hand, cfg.hand_height])
        q = kin.full_q(cfg.initial_head, self.arm_rest)
        arm = kin.arm_index
        dt = cfg.dt
        for _ in range(3000):
            p, R, J = kin.hand_state(q)
            err = target - p
            if np.linalg.norm(err) < 1e-9 and R[2, 2] < -1 + 1e-12:
                break
            n = float(np.linalg.norm(err))
            ref = p + err * min(1.0, cfg.max_reference_lead / max(n, 1e-300))
            bounds = ik.joint_velocity_bounds(
                q[arm], self._lower[arm], self._upper[arm], self._vmax[arm], dt, cfg.ik.limit_margin
            )
            q[arm] += ik.solve(J, p, R, np.zeros(3), ref, q[arm], self.arm_rest, bounds, cfg.ik) * dt
        else:
            raise ValueError(
                f"BodyConfig.initial_hand: {cfg.initial_hand} cannot be reached at height "
                f"{cfg.hand_height} m with the hand pointing down"
            )
        return q

    def reset(self) -> Observation:
        """Back to the initial posture at t = 0 (the scene is kept); returns the first observation."""
        self.multibody.set_state(self._q0, time=0.0)
        self.time = 0.0
        self.q_ref = self._q0.copy()
        self._holding = False
        self._hand_v = np.zeros(3)  # the hand velocity followed in the last period (after every limit)
        self.kinematics.update(self._q0)
        self.hand_ref = self.kinematics.hand_position()
        self._render()
        return self.observe(render=False)

    # ---- state ---------------------------------------------------------------------------------------------------
    @property
    def q(self) -> np.ndarray:
        """Measured joint positions (Pinocchio order)."""
        return self.multibody.q

    @property
    def head_q(self) -> np.ndarray:
        return self.multibody.q[self.kinematics.head_index]

    @property
    def arm_q(self) -> np.ndarray:
        return self.multibody.q[self.kinematics.arm_index]

    @property
    def hand_position(self) -> np.ndarray:
        return self.kinematics.hand_position(self.multibody.q)

    def _render(self) -> np.ndarray:
        self.kinematics.update(self.multibody.q)
        self._image = self.renderer.render(self.kinematics.camera_pose(), self.world.solids())
        return self._image

    def render_camera(self) -> np.ndarray:
        """Render the camera image of the current state (without stepping)."""
        return self._render().copy()

    def observe(self, render: bool = True) -> Observation:
        """The current observation; ``render=False`` reuses the last rendered image."""
        q = self.multibody.q
        self.kinematics.update(q)
        if render:
            self._render()
        kin = self.kinematics
        return Observation(
            time=self.time,
            image=self._image.copy(),
            intrinsics=self.intrinsics,
            head_q=q[kin.head_index],
            arm_q=q[kin.arm_index],
            hand_pos=kin.hand_position(),
        )

    # ---- commands ------------------------------------------------------------------------------------------------
    def _periods(self, dt: float | None) -> int:
        if dt is None:
            return 1
        n = dt / self.config.dt
        k = int(round(n))
        if not math.isfinite(n) or k < 1 or abs(n - k) > 1e-6:
            raise ValueError(f"dt = {dt} s is not a positive multiple of the control period {self.config.dt} s")
        return k

    def step(self, command: Command, dt: float | None = None, *, render: bool | None = None) -> Observation:
        """Apply ``command`` for ``dt`` (one or more whole control periods) and return the observation after it."""
        if not isinstance(command, Command):
            raise TypeError(f"Body.step expects a lookreach.interfaces.Command, got {type(command).__name__}")
        for _ in range(self._periods(dt)):
            self._control(command.head_velocity, command.hand_velocity)
        do_render = self.config.render if render is None else render
        return self.observe(render=do_render)

    def step_raw(
        self, head_velocity, hand_velocity, dt: float | None = None, *, render: bool | None = None
    ) -> Observation:
        """Like :meth:`step` for raw arrays (from the bus). A malformed array (not 2 / 3 finite numbers) is rejected:
        that part of the command becomes zero velocity (for the hand reached within ``max_hand_accel``, as any
        command is), ``rejected[reason]`` is counted and a warning logged."""
        head = self._validated("head_velocity", head_velocity, 2)
        hand = self._validated("hand_velocity", hand_velocity, 3)
        return self.step(Command(head, hand), dt, render=render)

    def hold(self, dt: float | None = None, *, render: bool | None = None) -> Observation:
        """Bring head and arm to rest and keep them there for ``dt`` (what the body does while it has no command).

        On the first period of a hold every joint reference moves to the servos' stopping point
        (:meth:`Multibody.stopping_point`, within the position limits) and stays there: no IK, so the null-space
        posture task does not keep the arm moving either. The hand reference becomes the hand at that posture, so a
        later :meth:`step` carries on from where the body stopped."""
        kin = self.kinematics
        for _ in range(self._periods(dt)):
            if not self._holding:
                self.q_ref = np.clip(self.multibody.stopping_point(), self._lower, self._upper)
                self.hand_ref = kin.hand_state(self.q_ref)[0].copy()
                self._hand_v = np.zeros(3)
                self._holding = True
            self.multibody.step(self.q_ref, np.zeros_like(self.q_ref))
            self.time = self.multibody.time
        do_render = self.config.render if render is None else render
        return self.observe(render=do_render)

    def _validated(self, name: str, value, size: int) -> np.ndarray:
        try:
            arr = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            return self._reject(f"{name}:not_numeric", f"{name}: not numeric: {value!r}", size)
        if arr.shape != (size,):
            return self._reject(f"{name}:wrong_length", f"{name}: expected {size} values, got shape {arr.shape}", size)
        if not np.all(np.isfinite(arr)):
            return self._reject(f"{name}:non_finite", f"{name}: NaN or inf in {arr.tolist()}", size)
        return arr

    def _reject(self, reason: str, message: str, size: int) -> np.ndarray:
        self.rejected[reason] += 1
        log.warning("body: rejected command (%s) at t = %.3f s; using zero velocity", message, self.time)
        return np.zeros(size)

    # ---- one control period --------------------------------------------------------------------------------------
    def _control(self, head_cmd: np.ndarray, hand_cmd: np.ndarray) -> None:
        cfg, kin, dt = self.config, self.kinematics, self.config.dt
        head, arm = kin.head_index, kin.arm_index
        self._holding = False
        q = self.multibody.q
        qd = np.zeros_like(q)

        # Head: velocity and position limits act on the joint reference.
        lo, hi = ik.joint_velocity_bounds(
            self.q_ref[head], self._lower[head], self._upper[head], self._vmax[head], dt, 0.0
        )
        qd[head] = np.clip(head_cmd, lo, hi)
        if np.any(np.abs(head_cmd) > self._vmax[head]):
            self.clamped["head_velocity"] += 1

        # Arm: hand reference, then the velocity IK.
        v = np.array(hand_cmd, dtype=float)
        keep_height = v[2] == 0.0
        speed = float(np.linalg.norm(v))
        if speed > cfg.max_hand_speed:
            v *= cfg.max_hand_speed / speed
            self.clamped["hand_speed"] += 1
        # Towards a side the velocity is held to what stops the hand there within the acceleration limit (the
        # discrete ramp's stopping distance is v^2 / (2 a) + v dt / 2), so that it decelerates into the side; at the
        # side a push outward is dropped (cap 0), before the acceleration limit, which then ramps only what the hand
        # can do. The room is counted from the reference or the hand, whichever is nearer the side: the reference is
        # kept within max_reference_lead of the hand, so a hand ahead of it takes it along.
        p, R, J = kin.hand_state(q)
        caps = np.full(3, np.inf)
        for i, (a, b) in enumerate(cfg.hand_bounds):
            room = min(self.hand_ref[i], p[i]) - a if v[i] < 0.0 else b - max(self.hand_ref[i], p[i])
            caps[i] = braking_speed(room, cfg.max_hand_accel, dt)
            if abs(v[i]) > caps[i]:
                v[i] = math.copysign(caps[i], v[i])
                self.clamped["hand_bounds"] += 1
        # The whole change of velocity is scaled, not each axis: the ramp keeps the direction of the jump.
        dv = v - self._hand_v
        jump = float(np.linalg.norm(dv))
        if jump > cfg.max_hand_accel * dt:
            v = self._hand_v + dv * (cfg.max_hand_accel * dt / jump)
            self.clamped["hand_accel"] += 1
            # A jump that turns the hand (other axes changing too) can slow the axis heading into a side by less
            # than the braking needs: that axis still comes down by a dt a period, or to its cap.
            for i in np.flatnonzero(np.abs(v) > caps):
                v[i] = math.copysign(max(caps[i], abs(self._hand_v[i]) - cfg.max_hand_accel * dt), v[i])
        ref = self.hand_ref + v * dt
        if keep_height:
            # Hold the constant height: the reference returns to it at a bounded speed.
            dz = cfg.hand_height - ref[2]
            ref[2] += float(np.clip(dz, -cfg.height_return_speed * dt, cfg.height_return_speed * dt))
        lead = ref - p
        n = float(np.linalg.norm(lead))
        if n > cfg.max_reference_lead:
            ref = p + lead * (cfg.max_reference_lead / n)
        # Last, so that the reference stays in the box even where the hand, which it is kept close to, is not.
        for i, (a, b) in enumerate(cfg.hand_bounds):
            if not a <= ref[i] <= b:
                ref[i] = min(max(ref[i], a), b)
                v[i] = 0.0
                self.clamped["hand_bounds"] += 1
        bounds = ik.joint_velocity_bounds(
            self.q_ref[arm], self._lower[arm], self._upper[arm], self._vmax[arm], dt, cfg.ik.limit_margin
        )
        qd[arm] = ik.solve(J, p, R, v, ref, q[arm], self.arm_rest, bounds, cfg.ik)
        self.hand_ref = ref
        self._hand_v = v

        self.multibody.step(self.q_ref, qd)
        self.q_ref = self.q_ref + qd * dt
        self.time = self.multibody.time
