"""ROS 2 messages <-> plain data, serialised as CDR with rosbags' type store (no ROS installation, no network).

Every ``decode_*`` function validates what it decodes and raises :class:`Rejected` with a short machine-readable
reason (counted in diagnostics) instead of letting a malformed message through or crashing the receiver.
Stamps travel as integer nanoseconds inside the nodes: the lockstep handshake compares stamps for equality, and integers
compare exactly where floats of sim time would not.
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from functools import lru_cache

import numpy as np

from bridge import keys
from lookreach.interfaces import ARM_JOINTS, HEAD_JOINTS, CameraIntrinsics, InterfaceError, Telemetry

JOINT_NAMES = HEAD_JOINTS + ARM_JOINTS

# Hard plausibility bounds for incoming commands: far above what the robot may do (the body clamps to its own limits),
# so anything beyond them is a broken sender, not a fast one.
MAX_HEAD_SPEED = 20.0  # rad/s
MAX_HAND_SPEED = 5.0  # m/s
MAX_JOINT_ABS = 4.0 * math.pi  # rad; no joint of the robot turns more than one revolution either way
MAX_POSITION_ABS = 100.0  # m; a hand or object position beyond this is nonsense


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
    if not 0 <= stamp.nanosec < 1_000_000_000:
        raise Rejected("bad_stamp", f"nanosec={stamp.nanosec}")
    return stamp.sec * 1_000_000_000 + stamp.nanosec


def _finite(name: str, values: np.ndarray, bound: float) -> np.ndarray:
    arr = np.asarray(values, dtype=float)
    if not np.all(np.isfinite(arr)):
        raise Rejected("non_finite", f"{name}={arr.tolist()}")
    if np.any(np.abs(arr) > bound):
        raise Rejected("out_of_range", f"{name}={arr.tolist()} beyond +-{bound}")
    return arr


def _frame(got: str, expected: str, allow_empty: bool = False) -> None:
    if got != expected and not (allow_empty and got == ""):
        raise Rejected("wrong_frame", f"frame_id {got!r}, expected {expected!r}")


# ---- camera ------------------------------------------------------------------------------------------------------


def encode_image(ns: int, image: np.ndarray, frame: str = keys.CAMERA_FRAME) -> bytearray:
    h, w, _ = image.shape
    msg = _types()["sensor_msgs/msg/Image"](
        header=_header(ns, frame),
        height=h,
        width=w,
        encoding="rgb8",
        is_bigendian=0,
        step=3 * w,
        data=np.ascontiguousarray(image, dtype=np.uint8).reshape(-1),
    )
    return serialize(msg, keys.IMAGE.msgtype)


def decode_image(data: bytes, intrinsics: CameraIntrinsics | None) -> tuple[int, np.ndarray]:
    """-> (stamp ns, H x W x 3 RGB). The size must match the last camera_info (the brain needs both to agree)."""
    msg = deserialize(data, keys.IMAGE.msgtype)
    if msg.encoding not in ("rgb8", "bgr8"):
        raise Rejected("unsupported_encoding", f"image encoding {msg.encoding!r} (rgb8 or bgr8)")
    h, w = int(msg.height), int(msg.width)
    if h <= 0 or w <= 0 or msg.step != 3 * w or len(msg.data) != msg.step * h:
        raise Rejected("wrong_size", f"image {w}x{h} step {msg.step} with {len(msg.data)} bytes")
    # Without camera_info yet (it travels on its own key and may be handled a moment later) the size is checked
    # again when the observation is assembled.
    if intrinsics is not None and (w, h) != (intrinsics.width, intrinsics.height):
        raise Rejected("wrong_size", f"image {w}x{h} but camera_info {intrinsics.width}x{intrinsics.height}")
    image = np.asarray(msg.data, dtype=np.uint8).reshape(h, w, 3)
    if msg.encoding == "bgr8":
        image = image[:, :, ::-1]
    return time_ns(msg.header.stamp), np.ascontiguousarray(image)


def encode_camera_info(ns: int, intr: CameraIntrinsics, frame: str = keys.CAMERA_FRAME) -> bytearray:
    t = _types()
    k = np.array([intr.fx, 0.0, intr.cx, 0.0, intr.fy, intr.cy, 0.0, 0.0, 1.0])
    p = np.array([intr.fx, 0.0, intr.cx, 0.0, 0.0, intr.fy, intr.cy, 0.0, 0.0, 0.0, 1.0, 0.0])
    msg = t["sensor_msgs/msg/CameraInfo"](
        header=_header(ns, frame),
        height=intr.height,
        width=intr.width,
        distortion_model="plumb_bob",
        d=np.zeros(5),
        k=k,
        r=np.eye(3).reshape(-1),
        p=p,
        binning_x=0,
        binning_y=0,
        roi=t["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
    )
    return serialize(msg, keys.CAMERA_INFO.msgtype)


def decode_camera_info(data: bytes) -> tuple[int, CameraIntrinsics]:
    msg = deserialize(data, keys.CAMERA_INFO.msgtype)
    k = np.asarray(msg.k, dtype=float)
    if k.shape != (9,):
        raise Rejected("wrong_length", f"camera_info K has {k.size} values")
    if not np.all(np.isfinite(k)):
        raise Rejected("non_finite", "camera_info K")
    try:
        intr = CameraIntrinsics(int(msg.width), int(msg.height), float(k[0]), float(k[4]), float(k[2]), float(k[5]))
    except InterfaceError as err:
        raise Rejected("out_of_range", str(err)) from None
    return time_ns(msg.header.stamp), intr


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
    velocity = np.empty(0) if head_qd is None or arm_qd is None else np.concatenate([head_qd, arm_qd]).astype(float)
    msg = _types()["sensor_msgs/msg/JointState"](
        header=_header(ns, ""),
        name=list(JOINT_NAMES),
        position=np.concatenate([head_q, arm_q]).astype(float),
        velocity=velocity,
        effort=np.empty(0),
    )
    return serialize(msg, keys.JOINT_STATES.msgtype)


def decode_joint_state(data: bytes) -> JointReading:
    """Joints are found by name (any order, extra joints ignored), as a real robot's joint_states may list more."""
    msg = deserialize(data, keys.JOINT_STATES.msgtype)
    names = list(msg.name)
    pos = np.asarray(msg.position, dtype=float)
    vel = np.asarray(msg.velocity, dtype=float)
    if len(pos) != len(names) or len(vel) not in (0, len(names)):
        raise Rejected("wrong_length", f"{len(names)} names, {len(pos)} positions, {len(vel)} velocities")
    index = {n: i for i, n in enumerate(names)}
    missing = [n for n in JOINT_NAMES if n not in index]
    if missing:
        raise Rejected("missing_joint", ",".join(missing))
    order = [index[n] for n in JOINT_NAMES]
    q = _finite("position", pos[order], MAX_JOINT_ABS)
    qd = _finite("velocity", vel[order], 1e3) if len(vel) else None
    return JointReading(
        stamp_ns=time_ns(msg.header.stamp),
        head_q=q[:2],
        arm_q=q[2:],
        head_qd=None if qd is None else qd[:2],
        arm_qd=None if qd is None else qd[2:],
    )


def encode_pose(ns: int, position: np.ndarray, frame: str = keys.BASE_FRAME) -> bytearray:
    t = _types()
    x, y, z = (float(v) for v in position)
    msg = t["geometry_msgs/msg/PoseStamped"](
        header=_header(ns, frame),
        pose=t["geometry_msgs/msg/Pose"](
            position=t["geometry_msgs/msg/Point"](x=x, y=y, z=z),
            orientation=t["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )
    return serialize(msg, keys.HAND_POSE.msgtype)


def decode_pose(data: bytes) -> tuple[int, np.ndarray]:
    msg = deserialize(data, keys.HAND_POSE.msgtype)
    _frame(msg.header.frame_id, keys.BASE_FRAME)
    p, o = msg.pose.position, msg.pose.orientation
    pos = _finite("position", np.array([p.x, p.y, p.z]), MAX_POSITION_ABS)
    _finite("orientation", np.array([o.x, o.y, o.z, o.w]), 1.0 + 1e-6)
    return time_ns(msg.header.stamp), pos


def encode_clock(ns: int) -> bytearray:
    return serialize(_types()["rosgraph_msgs/msg/Clock"](clock=_time(ns)), keys.CLOCK.msgtype)


def decode_clock(data: bytes) -> int:
    return time_ns(deserialize(data, keys.CLOCK.msgtype).clock)


# ---- commands ----------------------------------------------------------------------------------------------------


def encode_head_command(velocity: np.ndarray) -> bytearray:
    t = _types()
    layout = t["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0)
    msg = t["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(velocity, dtype=float))
    return serialize(msg, keys.HEAD_COMMAND.msgtype)


def decode_head_command(data: bytes) -> np.ndarray:
    """-> (pan, tilt) velocity [rad/s], the ros2_control forward-command order of the head joints."""
    msg = deserialize(data, keys.HEAD_COMMAND.msgtype)
    values = np.asarray(msg.data, dtype=float)[msg.layout.data_offset :]
    if values.shape != (2,):
        raise Rejected("wrong_length", f"head command has {values.size} values, expected 2 (pan, tilt)")
    return _finite("head velocity", values, MAX_HEAD_SPEED)


def encode_twist(ns: int, linear: np.ndarray, frame: str = keys.BASE_FRAME) -> bytearray:
    t = _types()
    vx, vy, vz = (float(v) for v in linear)
    msg = t["geometry_msgs/msg/TwistStamped"](
        header=_header(ns, frame),
        twist=t["geometry_msgs/msg/Twist"](
            linear=t["geometry_msgs/msg/Vector3"](x=vx, y=vy, z=vz),
            angular=t["geometry_msgs/msg/Vector3"](x=0.0, y=0.0, z=0.0),
        ),
    )
    return serialize(msg, keys.HAND_TWIST.msgtype)


def decode_twist(data: bytes) -> tuple[int, np.ndarray]:
    """-> (stamp ns, hand linear velocity in base_link [m/s]); the angular part must be finite and is not used."""
    msg = deserialize(data, keys.HAND_TWIST.msgtype)
    _frame(msg.header.frame_id, keys.BASE_FRAME, allow_empty=True)
    lin, ang = msg.twist.linear, msg.twist.angular
    v = _finite("linear", np.array([lin.x, lin.y, lin.z]), MAX_HAND_SPEED)
    _finite("angular", np.array([ang.x, ang.y, ang.z]), 1e3)
    return time_ns(msg.header.stamp), v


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
    # allow_nan=False would raise on a NaN activation; a brain bug must not kill the node, so NaN becomes null.
    doc = telemetry_document(telemetry, stamp_ns, extra)
    text = json.dumps(_nan_to_none(doc), separators=(",", ":"))
    return serialize(_types()["std_msgs/msg/String"](data=text), keys.TELEMETRY.msgtype)


def _nan_to_none(obj):
    if isinstance(obj, float) and not math.isfinite(obj):
        return None
    if isinstance(obj, dict):
        return {k: _nan_to_none(v) for k, v in obj.items()}
    if isinstance(obj, list):
        return [_nan_to_none(v) for v in obj]
    return obj


def decode_telemetry(data: bytes) -> dict:
    msg = deserialize(data, keys.TELEMETRY.msgtype)
    try:
        doc = json.loads(msg.data)
    except ValueError as err:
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
