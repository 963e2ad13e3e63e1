"""ROS 2 messages <-> plain data, serialised as CDR with rosbags' type store (no ROS installation, no network).

Every ``decode_*`` function validates what it decodes and raises :class:`Rejected` with a short machine-readable
reason (counted in diagnostics) instead of letting a malformed message through or crashing the receiver.
Stamps travel as integer nanoseconds inside the nodes: the lockstep handshake compares stamps for equality, and integers
compare exactly where floats of sim time would not.

The messages of a control period are written and read by bridge/cdr.py (the same bytes as rosbags, several times
faster); a payload that is not in the canonical little-endian layout is handed to rosbags' deserialiser, whose
verdict stands. The telemetry (a JSON document in a std_msgs/String, every step) takes the same path; diagnostics go
through rosbags alone.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass
from functools import lru_cache

import numpy as np
import orjson

from bridge import cdr, keys
from lookreach.interfaces import (
    ARM_JOINTS,
    HEAD_JOINTS,
    MAX_JOINT_ABS,
    MAX_POSITION_ABS,
    CameraIntrinsics,
    InterfaceError,
    Telemetry,
)

JOINT_NAMES = HEAD_JOINTS + ARM_JOINTS
_JOINT_LIST = list(JOINT_NAMES)

# Hard plausibility bounds for incoming commands: far above what the robot may do (the body clamps to its own limits),
# so anything beyond them is a broken sender, not a fast one. Those on sensed values are in lookreach.interfaces.
MAX_HEAD_SPEED = 20.0  # rad/s
MAX_HAND_SPEED = 5.0  # m/s


class Rejected(Exception):
    """A received message that is not accepted; ``reason`` is a short counter key, ``detail`` for the log."""

    def __init__(self, reason: str, detail: str = "") -> None:
        super().__init__(f"{reason}: {detail}" if detail else reason)
        self.reason = reason
        self.detail = detail


@lru_cache(maxsize=1)
def typestore():
    """The ROS 2 Jazzy type store of rosbags (built once; ~50 ms)."""
    from rosbags.typesys import Stores, get_typestore

    return get_typestore(Stores.ROS2_JAZZY)


def _types():
    return typestore().types


def warm_up() -> None:
    """Build rosbags' type store and the (de)serialisers of every topic's type now. rosbags makes both on first use
    (generated code, ~0.1 s holding the GIL in all); a node calls this before its control loop, so that the first
    diagnostics (0.5 s after start) or the first odd message does not stall a real-time period."""
    store = typestore()
    for topic in keys.TOPICS:
        store.get_msgdef(topic.msgtype)
    encode_diagnostics(0, [Status("warm-up", 0, "", "", {})])


def serialize(msg: object, typename: str) -> bytearray:
    # rosbags returns a read-only view of a fresh bytearray; handing Zenoh that bytearray avoids a copy that costs
    # ~100 us for a 230 kB image (a fresh allocation of that size page-faults on every frame).
    return typestore().serialize_cdr(msg, typename).obj


def deserialize(data: bytes, typename: str) -> object:
    """CDR bytes -> rosbags message; any failure (truncated, trailing bytes, bad strings, huge lengths) is rejected."""
    try:
        return typestore().deserialize_cdr(data, typename)
    except Exception as err:  # rosbags raises SerdeError, but garbage can trip numpy/struct/memory errors as well
        raise Rejected("decode_error", f"{typename}: {type(err).__name__}: {err}") from None


# ---- encodings -----------------------------------------------------------------------------------------------------

ACCEPTED_ENCODINGS = ("", "zenoh/bytes", "application/cdr")


def check_encoding(encoding: str, typename: str) -> None:
    """Accept untyped payloads (zenoh-bridge-ros2dds sends none) and CDR whose schema, if given, names ``typename``."""
    base, _, schema = encoding.partition(";")
    if base not in ACCEPTED_ENCODINGS:
        raise Rejected("wrong_encoding", f"expected CDR, got {encoding!r}")
    if schema and schema not in (typename, _dds_name(typename)):
        raise Rejected("wrong_type", f"expected {typename}, got {schema}")


def _dds_name(typename: str) -> str:
    """The DDS spelling of a ROS 2 type name: sensor_msgs/msg/Image -> sensor_msgs::msg::dds_::Image_."""
    pkg, kind, name = typename.split("/")
    return f"{pkg}::{kind}::dds_::{name}_"


# ---- stamps ------------------------------------------------------------------------------------------------------


def seconds_to_ns(t: float) -> int:
    return int(round(t * 1e9))


def _time(ns: int):
    sec, nanosec = divmod(int(ns), 1_000_000_000)
    return _types()["builtin_interfaces/msg/Time"](sec=sec, nanosec=nanosec)


def _header(ns: int, frame: str):
    return _types()["std_msgs/msg/Header"](stamp=_time(ns), frame_id=frame)


def time_ns(stamp) -> int:
    return _stamp_ns(stamp.sec, stamp.nanosec)


def _stamp_ns(sec: int, nanosec: int) -> int:
    if not 0 <= nanosec < 1_000_000_000:
        raise Rejected("bad_stamp", f"nanosec={nanosec}")
    return sec * 1_000_000_000 + nanosec


def _finite(name: str, values: np.ndarray, bound: float) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    # One pass that fails on NaN, inf and out-of-range alike (comparisons with NaN are false); for the few values of
    # a command or a pose, plain floats are several times faster than numpy's reductions.
    if arr.size <= 16:
        ok = all(-bound <= v <= bound for v in arr.tolist())
    else:
        ok = bool(np.all(np.abs(arr) <= bound))
    if not ok:
        if not np.all(np.isfinite(arr)):
            raise Rejected("non_finite", f"{name}={arr.tolist()}")
        raise Rejected("out_of_range", f"{name}={arr.tolist()} beyond +-{bound}")
    return arr


def _frame(got: str, expected: str, allow_empty: bool = False) -> None:
    if got != expected and not (allow_empty and got == ""):
        raise Rejected("wrong_frame", f"frame_id {got!r}, expected {expected!r}")


# ---- camera ------------------------------------------------------------------------------------------------------


# The messages of a control period are a stamp, a constant layout and a few values: each layout after its stamp is
# written once by cdr.Writer (so the bytes are the Writer's, which tests/bridge/test_cdr.py checks against rosbags) and
# kept; a message is then the stamp, that layout and its packed values.


@lru_cache(maxsize=8)
def _image_layout(height: int, width: int, frame: str) -> bytes:
    """An rgb8 Image after its stamp, up to and including the pixel count."""
    out = cdr.Writer()
    out.header(0, frame)
    out.u32(height)
    out.u32(width)
    out.string("rgb8")
    out.u8(0)  # is_bigendian
    out.u32(3 * width)
    out.u32(3 * width * height)  # the pixels' sequence length (aligned: the step is a u32 before it)
    return bytes(out.buf[cdr.AFTER_STAMP :])


def encode_image(ns: int, image: np.ndarray, frame: str = keys.CAMERA_FRAME) -> bytearray:
    if image.ndim != 3 or image.shape[2] != 3 or image.size == 0:
        raise ValueError(f"encode_image: expected a non-empty H x W x 3 rgb8 image, got shape {image.shape}")
    h, w, _ = image.shape
    pixels = memoryview(np.ascontiguousarray(image, dtype=np.uint8)).cast("B")
    return cdr.stamped(ns, _image_layout(h, w, frame), pixels)


def _image_fields(data: bytes):
    try:
        r = cdr.Reader(data)
        stamp = r.stamp()
        r.string()
        height, width, encoding = r.u32(), r.u32(), r.string()
        r.u8()
        step, pixels = r.u32(), r.u8_sequence()
        r.end()
        return stamp, height, width, encoding, step, pixels
    except cdr.NotCanonical:
        msg = deserialize(data, keys.IMAGE.msgtype)
        stamp = (msg.header.stamp.sec, msg.header.stamp.nanosec)
        return stamp, msg.height, msg.width, msg.encoding, msg.step, msg.data


def decode_image(data: bytes, intrinsics: CameraIntrinsics | None) -> tuple[int, np.ndarray]:
    """-> (stamp ns, H x W x 3 RGB). The size must match the last camera_info (the brain needs both to agree)."""
    stamp, height, width, encoding, step, pixels = _image_fields(data)
    if encoding not in ("rgb8", "bgr8"):
        raise Rejected("unsupported_encoding", f"image encoding {encoding!r} (rgb8 or bgr8)")
    h, w = int(height), int(width)
    if h <= 0 or w <= 0 or step != 3 * w or len(pixels) != step * h:
        raise Rejected("wrong_size", f"image {w}x{h} step {step} with {len(pixels)} bytes")
    # Without camera_info yet (it travels on its own key and may be handled a moment later) the size is checked
    # again when the observation is assembled.
    if intrinsics is not None and (w, h) != (intrinsics.width, intrinsics.height):
        raise Rejected("wrong_size", f"image {w}x{h} but camera_info {intrinsics.width}x{intrinsics.height}")
    image = np.asarray(pixels, dtype=np.uint8).reshape(h, w, 3)
    if encoding == "bgr8":
        image = image[:, :, ::-1]
    return _stamp_ns(*stamp), np.ascontiguousarray(image)


_IDENTITY_3 = np.eye(3).reshape(-1)


def encode_camera_info(ns: int, intr: CameraIntrinsics, frame: str = keys.CAMERA_FRAME) -> bytearray:
    return cdr.stamped(ns, _camera_info_layout(intr, frame))


@lru_cache(maxsize=8)
def _camera_info_layout(intr: CameraIntrinsics, frame: str) -> bytes:
    """A CameraInfo after its stamp (nothing else in it changes from frame to frame)."""
    out = cdr.Writer()
    out.header(0, frame)
    out.u32(intr.height)
    out.u32(intr.width)
    out.string("plumb_bob")
    out.f64_sequence(np.zeros(5))  # d
    out.f64_array([intr.fx, 0.0, intr.cx, 0.0, intr.fy, intr.cy, 0.0, 0.0, 1.0])  # k
    out.f64_array(_IDENTITY_3)  # r
    out.f64_array([intr.fx, 0.0, intr.cx, 0.0, 0.0, intr.fy, intr.cy, 0.0, 0.0, 0.0, 1.0, 0.0])  # p
    for _ in range(6):  # binning_x, binning_y, roi x_offset, y_offset, height, width
        out.u32(0)
    out.u8(0)  # roi.do_rectify
    return bytes(out.buf[cdr.AFTER_STAMP :])


def _camera_info_fields(data: bytes):
    try:
        r = cdr.Reader(data)
        stamp = r.stamp()
        r.string()
        height, width = r.u32(), r.u32()
        r.string()
        r.f64_sequence()
        k = r.f64_array(9)
        r.f64_array(9)
        r.f64_array(12)
        for _ in range(6):
            r.u32()
        r.u8()
        r.end()
        return stamp, height, width, k
    except cdr.NotCanonical:
        msg = deserialize(data, keys.CAMERA_INFO.msgtype)
        return (msg.header.stamp.sec, msg.header.stamp.nanosec), msg.height, msg.width, msg.k


_last_camera_info: tuple[bytes, CameraIntrinsics] | None = None  # (payload after the stamp, its intrinsics)


def decode_camera_info(data: bytes) -> tuple[int, CameraIntrinsics]:
    global _last_camera_info
    last = _last_camera_info
    if last is not None and data[:4] == cdr.LITTLE_ENDIAN and data[12:] == last[0]:
        # The same camera as in the last message (the usual case: it comes with every frame): only the stamp is new.
        r = cdr.Reader(data)
        return _stamp_ns(*r.stamp()), last[1]
    stamp, intr = _decode_camera_info(data)
    if data[:4] == cdr.LITTLE_ENDIAN:
        _last_camera_info = (bytes(data[12:]), intr)
    return stamp, intr


def _decode_camera_info(data: bytes) -> tuple[int, CameraIntrinsics]:
    stamp, height, width, k = _camera_info_fields(data)
    k = np.asarray(k, dtype=float)
    if k.shape != (9,):
        raise Rejected("wrong_length", f"camera_info K has {k.size} values")
    if not np.all(np.isfinite(k)):
        raise Rejected("non_finite", "camera_info K")
    try:
        intr = CameraIntrinsics(int(width), int(height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))
    except InterfaceError as err:
        raise Rejected("out_of_range", str(err)) from None
    return _stamp_ns(*stamp), intr


# ---- proprioception --------------------------------------------------------------------------------------------------


@dataclass(frozen=True)
class JointReading:
    stamp_ns: int
    head_q: np.ndarray
    arm_q: np.ndarray
    head_qd: np.ndarray | None = None
    arm_qd: np.ndarray | None = None


def encode_joint_state(
    ns: int,
    head_q: np.ndarray,
    arm_q: np.ndarray,
    head_qd: np.ndarray | None = None,
    arm_qd: np.ndarray | None = None,
) -> bytearray:
    position = np.concatenate([head_q, arm_q]).astype("<f8")
    if head_qd is None or arm_qd is None:
        head, middle, tail = _joint_state_layout(position.size, 0)
        return cdr.stamped(ns, head, position.tobytes(), middle, tail)
    velocity = np.concatenate([head_qd, arm_qd]).astype("<f8")
    head, middle, tail = _joint_state_layout(position.size, velocity.size)
    return cdr.stamped(ns, head, position.tobytes(), middle, velocity.tobytes(), tail)


@lru_cache(maxsize=8)
def _joint_state_layout(n_position: int, n_velocity: int) -> tuple[bytes, bytes, bytes]:
    """A JointState of our joints after its stamp, cut where the positions and the velocities go."""
    out = cdr.Writer()
    out.header(0, "")
    out.strings(JOINT_NAMES)
    out.u32(n_position)
    out.align(8)
    head, mark = bytes(out.buf[cdr.AFTER_STAMP :]), len(out.buf) + 8 * n_position
    out.buf += bytes(8 * n_position)
    out.u32(n_velocity)
    if n_velocity:
        out.align(8)
    middle, mark = bytes(out.buf[mark:]), len(out.buf) + 8 * n_velocity
    out.buf += bytes(8 * n_velocity)
    out.f64_sequence(np.empty(0))  # effort
    return head, middle, bytes(out.buf[mark:])


def _joint_state_fields(data: bytes):
    try:
        r = cdr.Reader(data)
        stamp = r.stamp()
        r.string()
        names, position, velocity = r.strings(JOINT_NAMES), r.f64_sequence(), r.f64_sequence()
        r.f64_sequence()
        r.end()
        return stamp, names, position, velocity
    except cdr.NotCanonical:
        msg = deserialize(data, keys.JOINT_STATES.msgtype)
        return (msg.header.stamp.sec, msg.header.stamp.nanosec), list(msg.name), msg.position, msg.velocity


def decode_joint_state(data: bytes) -> JointReading:
    """Joints are found by name (any order, extra joints ignored), as a real robot's joint_states may list more."""
    stamp, names, position, velocity = _joint_state_fields(data)
    pos = np.asarray(position, dtype=float)
    vel = np.asarray(velocity, dtype=float)
    if len(pos) != len(names) or len(vel) not in (0, len(names)):
        raise Rejected("wrong_length", f"{len(names)} names, {len(pos)} positions, {len(vel)} velocities")
    if names != _JOINT_LIST:  # another robot's order or more joints: pick ours by name
        index = {n: i for i, n in enumerate(names)}
        if len(index) != len(names):  # which of two values is the joint's? neither can be trusted
            seen: set[str] = set()
            twice = sorted({n for n in names if n in seen or seen.add(n)})  # linear: a message may name 10^5
            raise Rejected("duplicate_joint", ",".join(twice)[:200])
        missing = [n for n in JOINT_NAMES if n not in index]
        if missing:
            raise Rejected("missing_joint", ",".join(missing))
        order = [index[n] for n in JOINT_NAMES]
        pos = pos[order]
        vel = vel[order] if len(vel) else vel
    q = _finite("position", pos, MAX_JOINT_ABS)
    qd = _finite("velocity", vel, 1e3) if len(vel) else None
    return JointReading(
        stamp_ns=_stamp_ns(*stamp),
        head_q=q[:2],
        arm_q=q[2:],
        head_qd=None if qd is None else qd[:2],
        arm_qd=None if qd is None else qd[2:],
    )


@lru_cache(maxsize=8)
def _header_layout(frame: str) -> bytes:
    """A header after its stamp, padded for the float64 fields that follow it (PoseStamped, TwistStamped)."""
    out = cdr.Writer()
    out.header(0, frame)
    out.align(8)
    return bytes(out.buf[cdr.AFTER_STAMP :])


_POSE = struct.Struct("<7d")
_TWIST = struct.Struct("<6d")


def encode_pose(ns: int, position: np.ndarray, frame: str = keys.BASE_FRAME) -> bytearray:
    x, y, z = (float(v) for v in position)
    return cdr.stamped(ns, _header_layout(frame), _POSE.pack(x, y, z, 0.0, 0.0, 0.0, 1.0))  # orientation: identity


def _stamped_f64_fields(data: bytes, msgtype: str, n: int, values):
    """Header + n float64 (PoseStamped, TwistStamped) -> (stamp, frame_id, values); ``values(msg)`` for rosbags."""
    try:
        r = cdr.Reader(data)
        stamp, frame = r.stamp(), r.string()
        out = r.f64_array(n)
        r.end()
        return stamp, frame, out
    except cdr.NotCanonical:
        msg = deserialize(data, msgtype)
        return (msg.header.stamp.sec, msg.header.stamp.nanosec), msg.header.frame_id, np.array(values(msg))


def _pose_values(msg) -> list[float]:
    p, o = msg.pose.position, msg.pose.orientation
    return [p.x, p.y, p.z, o.x, o.y, o.z, o.w]


def decode_pose(data: bytes) -> tuple[int, np.ndarray]:
    stamp, frame, values = _stamped_f64_fields(data, keys.HAND_POSE.msgtype, 7, _pose_values)
    _frame(frame, keys.BASE_FRAME)
    pos = _finite("position", values[:3], MAX_POSITION_ABS)
    _finite("orientation", values[3:], 1.0 + 1e-6)
    return _stamp_ns(*stamp), pos


def encode_clock(ns: int) -> bytearray:
    out = cdr.Writer()
    out.stamp(ns)
    return out.buf


def decode_clock(data: bytes) -> int:
    try:
        r = cdr.Reader(data)
        stamp = r.stamp()
        r.end()
        return _stamp_ns(*stamp)
    except cdr.NotCanonical:
        return time_ns(deserialize(data, keys.CLOCK.msgtype).clock)


# ---- commands ----------------------------------------------------------------------------------------------------


def encode_head_command(velocity: np.ndarray) -> bytearray:
    out = cdr.Writer()
    out.u32(0)  # layout.dim: empty
    out.u32(0)  # layout.data_offset
    out.f64_sequence(velocity)
    return out.buf


def _head_command_fields(data: bytes):
    try:
        r = cdr.Reader(data)
        for _ in range(r.u32()):  # layout.dim: label, size, stride
            r.string()
            r.u32()
            r.u32()
        offset, values = r.u32(), r.f64_sequence()
        r.end()
        return offset, values
    except cdr.NotCanonical:
        msg = deserialize(data, keys.HEAD_COMMAND.msgtype)
        return msg.layout.data_offset, msg.data


def decode_head_command(data: bytes) -> np.ndarray:
    """-> (pan, tilt) velocity [rad/s], the ros2_control forward-command order of the head joints."""
    offset, data_values = _head_command_fields(data)
    values = np.asarray(data_values, dtype=float)[offset:]
    if values.shape != (2,):
        raise Rejected("wrong_length", f"head command has {values.size} values, expected 2 (pan, tilt)")
    return _finite("head velocity", values, MAX_HEAD_SPEED)


def encode_twist(ns: int, linear: np.ndarray, frame: str = keys.BASE_FRAME) -> bytearray:
    vx, vy, vz = (float(v) for v in linear)
    return cdr.stamped(ns, _header_layout(frame), _TWIST.pack(vx, vy, vz, 0.0, 0.0, 0.0))  # linear, angular


def _twist_values(msg) -> list[float]:
    lin, ang = msg.twist.linear, msg.twist.angular
    return [lin.x, lin.y, lin.z, ang.x, ang.y, ang.z]


def decode_twist(data: bytes) -> tuple[int, np.ndarray]:
    """-> (stamp ns, hand linear velocity in base_link [m/s]); the angular part must be finite and is not used."""
    stamp, frame, values = _stamped_f64_fields(data, keys.HAND_TWIST.msgtype, 6, _twist_values)
    _frame(frame, keys.BASE_FRAME, allow_empty=True)
    v = _finite("linear", values[:3], MAX_HAND_SPEED)
    _finite("angular", values[3:], 1e3)
    return _stamp_ns(*stamp), v


# ---- telemetry and diagnostics ---------------------------------------------------------------------------------------


def telemetry_document(telemetry: Telemetry, stamp_ns: int, extra: dict | None = None) -> dict:
    """The JSON document of ``<ns>/brain/telemetry`` (documented in bridge/README.md)."""
    doc = {
        "stamp_ns": int(stamp_ns),
        "time": float(telemetry.time),
        "nodes": {k: float(v) for k, v in telemetry.nodes.items()},
        "peaks": {k: [float(x) for x in v] for k, v in telemetry.peaks.items()},
        "gates": {k: float(v) for k, v in telemetry.gates.items()},
        "counters": {k: int(v) for k, v in telemetry.counters.items()},
    }
    if extra:
        doc.update(extra)
    return doc


def encode_telemetry(telemetry: Telemetry, stamp_ns: int, extra: dict | None = None) -> bytearray:
    # orjson writes NaN and infinities as null (a brain bug must not make the node send invalid JSON) and every float
    # in its shortest round-trip form, as json does, at about a tenth of json's cost for this document (it was
    # ~90 us of every brain step over the bus).
    return cdr.string_message(orjson.dumps(telemetry_document(telemetry, stamp_ns, extra)))


def decode_telemetry(data: bytes) -> dict:
    try:
        r = cdr.Reader(data)
        text = r.string()
        r.end()
    except cdr.NotCanonical:
        text = deserialize(data, keys.TELEMETRY.msgtype).data
    try:
        doc = orjson.loads(text)
    except orjson.JSONDecodeError as err:
        raise Rejected("decode_error", f"telemetry JSON: {err}") from None
    if not isinstance(doc, dict):
        raise Rejected("decode_error", "telemetry is not a JSON object")
    return doc


@dataclass(frozen=True)
class Status:
    """One diagnostic_msgs/DiagnosticStatus: level 0 OK, 1 WARN, 2 ERROR, 3 STALE."""

    name: str
    level: int
    message: str
    hardware_id: str
    values: dict[str, str]


def encode_diagnostics(ns: int, statuses: list[Status]) -> bytearray:
    t = _types()
    msg = t["diagnostic_msgs/msg/DiagnosticArray"](
        header=_header(ns, ""),
        status=[
            t["diagnostic_msgs/msg/DiagnosticStatus"](
                level=int(s.level),
                name=s.name,
                message=s.message,
                hardware_id=s.hardware_id,
                values=[t["diagnostic_msgs/msg/KeyValue"](key=k, value=str(v)) for k, v in s.values.items()],
            )
            for s in statuses
        ],
    )
    return serialize(msg, keys.DIAGNOSTICS.msgtype)


def decode_diagnostics(data: bytes) -> tuple[int, list[Status]]:
    msg = deserialize(data, keys.DIAGNOSTICS.msgtype)
    out = []
    for s in msg.status:
        level = s.level if isinstance(s.level, int) else int.from_bytes(bytes(s.level), "little")
        out.append(Status(s.name, level, s.message, s.hardware_id, {kv.key: kv.value for kv in s.values}))
    return time_ns(msg.header.stamp), out
