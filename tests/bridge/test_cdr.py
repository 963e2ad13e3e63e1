"""bridge/cdr.py writes exactly rosbags' bytes, and its readers agree with rosbags or hand the payload over to it."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from rostypes import TS, T

from bridge import codecs
from bridge.codecs import JOINT_NAMES, Rejected
from lookreach.interfaces import CameraIntrinsics

finite = st.floats(-4.0, 4.0, allow_nan=False)
stamps = st.integers(0, 2**40)
frames = st.text(st.characters(codec="utf-8", exclude_characters="\x00"), max_size=12)


def _time(ns: int):
    return T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9)


def _header(ns: int, frame: str):
    return T["std_msgs/msg/Header"](stamp=_time(ns), frame_id=frame)


def _ros(msg, typename: str, little_endian: bool = True) -> bytes:
    return bytes(TS.serialize_cdr(msg, typename, little_endian=little_endian))


def _ros_pose(ns, p, frame="base_link"):
    return T["geometry_msgs/msg/PoseStamped"](
        header=_header(ns, frame),
        pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=p[0], y=p[1], z=p[2]),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )


def _ros_twist(ns, v, frame="base_link"):
    vec = T["geometry_msgs/msg/Vector3"]
    return T["geometry_msgs/msg/TwistStamped"](
        header=_header(ns, frame),
        twist=T["geometry_msgs/msg/Twist"](linear=vec(x=v[0], y=v[1], z=v[2]), angular=vec(x=0.0, y=0.0, z=0.0)),
    )


def _ros_joints(ns, names, pos, vel, frame=""):
    return T["sensor_msgs/msg/JointState"](
        header=_header(ns, frame),
        name=list(names),
        position=np.asarray(pos),
        velocity=np.asarray(vel),
        effort=np.empty(0),
    )


def _ros_head(values, dims=()):
    dim = [T["std_msgs/msg/MultiArrayDimension"](label=label, size=size, stride=size) for label, size in dims]
    layout = T["std_msgs/msg/MultiArrayLayout"](dim=dim, data_offset=0)
    return T["std_msgs/msg/Float64MultiArray"](layout=layout, data=np.asarray(values, dtype=float))


def _ros_info(ns, intr, frame="camera_optical_frame"):
    k = np.array([intr.fx, 0.0, intr.cx, 0.0, intr.fy, intr.cy, 0.0, 0.0, 1.0])
    p = np.array([intr.fx, 0.0, intr.cx, 0.0, 0.0, intr.fy, intr.cy, 0.0, 0.0, 0.0, 1.0, 0.0])
    return T["sensor_msgs/msg/CameraInfo"](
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
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
    )


def _ros_image(ns, image, frame="camera_optical_frame", encoding="rgb8"):
    h, w, _ = image.shape
    return T["sensor_msgs/msg/Image"](
        header=_header(ns, frame),
        height=h,
        width=w,
        encoding=encoding,
        is_bigendian=0,
        step=3 * w,
        data=image.reshape(-1),
    )


@settings(max_examples=60, deadline=None)
@given(
    stamps,
    st.lists(finite, min_size=3, max_size=3),
    st.lists(finite, min_size=9, max_size=9),
    st.lists(finite, min_size=9, max_size=9),
    st.booleans(),
)
def test_writers_match_rosbags_byte_for_byte(ns, p, q, qd, with_velocity):
    p, q, qd = np.array(p), np.array(q), np.array(qd)
    assert bytes(codecs.encode_pose(ns, p)) == _ros(_ros_pose(ns, p), "geometry_msgs/msg/PoseStamped")
    assert bytes(codecs.encode_twist(ns, p)) == _ros(_ros_twist(ns, p), "geometry_msgs/msg/TwistStamped")
    assert bytes(codecs.encode_head_command(q[:2])) == _ros(_ros_head(q[:2]), "std_msgs/msg/Float64MultiArray")
    assert bytes(codecs.encode_clock(ns)) == _ros(
        T["rosgraph_msgs/msg/Clock"](clock=_time(ns)), "rosgraph_msgs/msg/Clock"
    )
    vel = qd if with_velocity else np.empty(0)
    ours = codecs.encode_joint_state(ns, q[:2], q[2:], *((qd[:2], qd[2:]) if with_velocity else (None, None)))
    assert bytes(ours) == _ros(_ros_joints(ns, JOINT_NAMES, q, vel), "sensor_msgs/msg/JointState")


@pytest.mark.parametrize("size", [(1, 1), (3, 2), (320, 240), (7, 5)])
def test_camera_writers_match_rosbags(size):
    w, h = size
    intr = CameraIntrinsics(w, h, 277.25, 276.5, w / 2 - 0.5, h / 2 - 0.5)
    image = np.random.default_rng(w).integers(0, 256, (h, w, 3), dtype=np.uint8)
    ns = 1_234_567_891
    assert bytes(codecs.encode_camera_info(ns, intr)) == _ros(_ros_info(ns, intr), "sensor_msgs/msg/CameraInfo")
    assert bytes(codecs.encode_image(ns, image)) == _ros(_ros_image(ns, image), "sensor_msgs/msg/Image")


@settings(max_examples=60, deadline=None)
@given(stamps, frames, st.lists(finite, min_size=3, max_size=3), st.permutations(JOINT_NAMES), st.booleans())
def test_readers_agree_with_rosbags_on_other_senders_layouts(ns, frame, v, names, little_endian):
    """Other frames (other padding), joint orders, layouts with dimensions, and big-endian CDR (read by rosbags)."""
    v = np.array(v)
    twist = _ros(_ros_twist(ns, v, frame), "geometry_msgs/msg/TwistStamped", little_endian)
    if frame in ("", "base_link"):
        stamp, got = codecs.decode_twist(twist)
        assert stamp == ns and np.array_equal(got, v)
    else:
        with pytest.raises(Rejected, match="wrong_frame"):
            codecs.decode_twist(twist)
    q = np.arange(9.0) / 10
    order = [JOINT_NAMES.index(n) for n in names]
    js = _ros(_ros_joints(ns, names, q[order], q[order] * 2, frame), "sensor_msgs/msg/JointState", little_endian)
    reading = codecs.decode_joint_state(js)
    assert reading.stamp_ns == ns and np.array_equal(reading.head_q, q[:2]) and np.array_equal(reading.arm_q, q[2:])
    assert np.array_equal(reading.arm_qd, 2 * q[2:])
    head = _ros(_ros_head([*v[:2], 9.0], [(frame, 3)]), "std_msgs/msg/Float64MultiArray", little_endian)
    with pytest.raises(Rejected, match="wrong_length"):
        codecs.decode_head_command(head)
    head = _ros(_ros_head(v[:2], [(frame, 2)]), "std_msgs/msg/Float64MultiArray", little_endian)
    assert np.array_equal(codecs.decode_head_command(head), v[:2])
    pose = _ros(_ros_pose(ns, v), "geometry_msgs/msg/PoseStamped", little_endian)
    stamp, got = codecs.decode_pose(pose)
    assert stamp == ns and np.array_equal(got, v)
    intr = CameraIntrinsics(4, 3, 2.5, 2.0, 1.5, 1.0)
    stamp, got = codecs.decode_camera_info(
        _ros(_ros_info(ns, intr, frame), "sensor_msgs/msg/CameraInfo", little_endian)
    )
    assert stamp == ns and got == intr
    image = np.arange(36, dtype=np.uint8).reshape(3, 4, 3)
    stamp, got = codecs.decode_image(_ros(_ros_image(ns, image, frame), "sensor_msgs/msg/Image", little_endian), intr)
    assert stamp == ns and np.array_equal(got, image)
    assert (
        codecs.decode_clock(
            _ros(T["rosgraph_msgs/msg/Clock"](clock=_time(ns)), "rosgraph_msgs/msg/Clock", little_endian)
        )
        == ns
    )


def test_camera_info_memo_follows_changes():
    a, b = CameraIntrinsics(4, 3, 2.5, 2.0, 1.5, 1.0), CameraIntrinsics(4, 3, 3.5, 2.0, 1.5, 1.0)
    for ns, intr in ((1, a), (2, a), (3, b), (4, a)):
        assert codecs.decode_camera_info(codecs.encode_camera_info(ns, intr)) == (ns, intr)
    bad = bytearray(codecs.encode_camera_info(5, a))
    bad[-1] = 7  # do_rectify is not a bool: rosbags' verdict, not the memo's
    codecs.decode_camera_info(bytes(codecs.encode_camera_info(6, a)))
    try:
        stamp, intr = codecs.decode_camera_info(bytes(bad))
    except Rejected as rej:
        assert rej.reason == "decode_error"
    else:
        assert (stamp, intr) == (5, a)


@pytest.mark.parametrize("cut", [1, 3, 4, 7, 9])
def test_truncated_or_padded_payloads_get_rosbags_verdict(cut):
    cases = (
        (codecs.encode_pose(5, np.zeros(3)), codecs.decode_pose, "geometry_msgs/msg/PoseStamped"),
        (codecs.encode_twist(5, np.zeros(3)), codecs.decode_twist, "geometry_msgs/msg/TwistStamped"),
        (
            codecs.encode_joint_state(5, np.zeros(2), np.zeros(7)),
            codecs.decode_joint_state,
            "sensor_msgs/msg/JointState",
        ),
        (codecs.encode_head_command(np.zeros(2)), codecs.decode_head_command, "std_msgs/msg/Float64MultiArray"),
        (codecs.encode_clock(5), codecs.decode_clock, "rosgraph_msgs/msg/Clock"),
    )
    for payload, decode, typename in cases:
        payload = bytes(payload)
        for broken in (payload[:-cut], payload + bytes(cut)):
            try:
                codecs.deserialize(broken, typename)
            except Rejected:
                with pytest.raises(Rejected, match="decode_error"):
                    decode(broken)
            else:  # rosbags takes a little end padding: so do we
                decode(broken)
