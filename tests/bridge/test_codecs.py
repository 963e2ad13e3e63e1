"""Codecs and the key table, without processes: round trips, rosbags interoperability, every rejection reason."""

from __future__ import annotations

import math

import numpy as np
import pytest
import rostypes

from bridge import codecs, keys
from bridge.body_node import pack_stamp, unpack_stamp
from bridge.codecs import Rejected
from bridge.controllers import IdleController, available_controllers, make_controller, register_controller
from lookreach.interfaces import CameraIntrinsics, Telemetry

INTR = CameraIntrinsics(320, 240, 277.0, 277.0, 159.5, 119.5)


def test_key_table_is_the_design_contract():
    k = keys.Keys("caren")
    table = {t.key("caren"): t.msgtype for t in keys.TOPICS}
    assert table == {
        "caren/camera/image_raw": "sensor_msgs/msg/Image",
        "caren/camera/camera_info": "sensor_msgs/msg/CameraInfo",
        "caren/joint_states": "sensor_msgs/msg/JointState",
        "caren/hand/pose": "geometry_msgs/msg/PoseStamped",
        "caren/head_controller/commands": "std_msgs/msg/Float64MultiArray",
        "caren/servo_node/delta_twist_cmds": "geometry_msgs/msg/TwistStamped",
        "caren/clock": "rosgraph_msgs/msg/Clock",
        "caren/brain/telemetry": "std_msgs/msg/String",
        "caren/diagnostics": "diagnostic_msgs/msg/DiagnosticArray",
    }
    assert keys.Keys("lab/robot2").hand_twist == "lab/robot2/servo_node/delta_twist_cmds"
    assert k.alive_body == "caren/alive/body"
    for bad in ("", "a/*", "/caren", "caren/", "a//b", "x$y"):
        with pytest.raises(ValueError):
            keys.Keys(bad)


def test_round_trips_and_rosbags_reads_what_we_write():
    rng = np.random.default_rng(1)
    img = rng.integers(0, 256, (240, 320, 3), dtype=np.uint8)
    stamp = 12_345_678_901
    data = bytes(codecs.encode_image(stamp, img))
    assert codecs.decode_image(data, INTR)[0] == stamp
    assert np.array_equal(codecs.decode_image(data, INTR)[1], img)
    msg = rostypes.TS.deserialize_cdr(data, "sensor_msgs/msg/Image")
    assert (msg.width, msg.height, msg.encoding, msg.header.frame_id) == (320, 240, "rgb8", keys.CAMERA_FRAME)
    assert rostypes.stamp_ns(msg) == stamp

    assert codecs.decode_camera_info(codecs.encode_camera_info(stamp, INTR)) == (stamp, INTR)
    head_q, arm_q = np.array([0.1, -0.2]), np.linspace(-1, 1, 7)
    r = codecs.decode_joint_state(codecs.encode_joint_state(stamp, head_q, arm_q, np.ones(2), np.zeros(7)))
    assert r.stamp_ns == stamp and np.array_equal(r.head_q, head_q) and np.array_equal(r.arm_q, arm_q)
    assert codecs.decode_pose(codecs.encode_pose(stamp, [0.5, -0.1, 0.2]))[1].tolist() == [0.5, -0.1, 0.2]
    assert codecs.decode_twist(codecs.encode_twist(stamp, [0.01, 0.02, 0.0])) == (stamp, pytest.approx([0.01, 0.02, 0]))
    assert codecs.decode_head_command(codecs.encode_head_command([0.3, -0.4])).tolist() == [0.3, -0.4]
    assert codecs.decode_clock(codecs.encode_clock(stamp)) == stamp
    # what an outside ROS 2 sender writes, we read
    assert codecs.decode_twist(rostypes.twist([0.1, 0.0, -0.1], ns=5))[0] == 5
    assert codecs.decode_twist(rostypes.twist([0.1, 0.0, -0.1], frame=""))[1].tolist() == [0.1, 0.0, -0.1]


def _joint_state(names) -> bytes:
    msg = rostypes.T["sensor_msgs/msg/JointState"](
        header=rostypes.header(),
        name=list(names),
        position=np.zeros(len(names)),
        velocity=np.empty(0),
        effort=np.empty(0),
    )
    return bytes(rostypes.TS.serialize_cdr(msg, "sensor_msgs/msg/JointState"))


def test_joint_states_are_read_by_name_in_any_order():
    names = list(reversed(codecs.JOINT_NAMES)) + ["gripper"]
    pos = np.arange(10.0) * 0.1
    msg = rostypes.T["sensor_msgs/msg/JointState"](
        header=rostypes.header(), name=names, position=pos, velocity=np.empty(0), effort=np.empty(0)
    )
    r = codecs.decode_joint_state(bytes(rostypes.TS.serialize_cdr(msg, "sensor_msgs/msg/JointState")))
    assert r.head_q.tolist() == pytest.approx([0.8, 0.7]) and r.arm_q[0] == pytest.approx(0.6)
    assert r.head_qd is None


@pytest.mark.parametrize("shape", [(240, 320), (240, 320, 4), (240, 320, 1), (0, 320, 3)])
def test_only_non_empty_rgb_images_are_encoded(shape):
    # the Image's step and length say 3 bytes a pixel: anything else would go out as a malformed message
    with pytest.raises(ValueError, match="H x W x 3"):
        codecs.encode_image(0, np.zeros(shape, np.uint8))


def test_bgr_images_are_converted():
    img = np.zeros((240, 320, 3), np.uint8)
    img[..., 0] = 200  # red in RGB
    msg = rostypes.T["sensor_msgs/msg/Image"](
        header=rostypes.header(),
        height=240,
        width=320,
        encoding="bgr8",
        is_bigendian=0,
        step=960,
        data=img[:, :, ::-1].reshape(-1).copy(),
    )
    _, out = codecs.decode_image(bytes(rostypes.TS.serialize_cdr(msg, "sensor_msgs/msg/Image")), INTR)
    assert out[0, 0].tolist() == [200, 0, 0]


@pytest.mark.parametrize(
    ("decode", "payload", "reason"),
    [
        (codecs.decode_twist, b"\x00\x01\x00\x00garbage", "decode_error"),
        (codecs.decode_twist, rostypes.twist([math.nan, 0, 0]), "non_finite"),
        (codecs.decode_twist, rostypes.twist([50.0, 0, 0]), "out_of_range"),
        (codecs.decode_twist, rostypes.twist([0.1, 0, 0], frame="tool0"), "wrong_frame"),
        (codecs.decode_head_command, rostypes.head([0.1]), "wrong_length"),
        (codecs.decode_head_command, rostypes.head([math.inf, 0.0]), "non_finite"),
        (codecs.decode_pose, rostypes.twist([0, 0, 0]), "decode_error"),
        (codecs.decode_joint_state, b"", "decode_error"),
        (codecs.decode_joint_state, _joint_state(["head_pan", *codecs.JOINT_NAMES]), "duplicate_joint"),
        (
            lambda d: codecs.decode_image(d, INTR),
            bytes(codecs.encode_image(0, np.zeros((10, 10, 3), np.uint8))),
            "wrong_size",
        ),
    ],
)
def test_rejections(decode, payload, reason):
    with pytest.raises(Rejected) as err:
        decode(payload)
    assert err.value.reason == reason


def test_encoding_checks():
    codecs.check_encoding("zenoh/bytes", "sensor_msgs/msg/Image")
    codecs.check_encoding("application/cdr;sensor_msgs/msg/Image", "sensor_msgs/msg/Image")
    codecs.check_encoding("application/cdr;sensor_msgs::msg::dds_::Image_", "sensor_msgs/msg/Image")
    with pytest.raises(Rejected, match="wrong_type"):
        codecs.check_encoding("application/cdr;std_msgs/msg/String", "sensor_msgs/msg/Image")
    with pytest.raises(Rejected, match="wrong_encoding"):
        codecs.check_encoding("application/json", "sensor_msgs/msg/Image")


def test_telemetry_and_diagnostics_documents():
    tel = Telemetry(1.5, {"reach": 0.9, "bad": math.nan}, {"target": (1.0, 2.0)}, {"learn": 0.0}, {"reaches": 3})
    doc = codecs.decode_telemetry(codecs.encode_telemetry(tel, 7, {"mode": "reach"}))
    assert doc == {
        "stamp_ns": 7,
        "time": 1.5,
        "nodes": {"reach": 0.9, "bad": None},
        "peaks": {"target": [1.0, 2.0]},
        "gates": {"learn": 0.0},
        "counters": {"reaches": 3},
        "mode": "reach",
    }
    status = codecs.Status("lookreach/body", 1, "2 rejected", "caren", {"rejected/x:y": "2"})
    assert codecs.decode_diagnostics(codecs.encode_diagnostics(3, [status])) == (3, [status])


def test_telemetry_is_a_ros_string_with_exact_floats():
    rng = np.random.default_rng(4)
    values = [float(v) for v in rng.standard_normal(200) * 10.0 ** rng.integers(-20, 20, 200)]
    tel = Telemetry(0.01, {f"n{i}": v for i, v in enumerate(values)}, {"p": (math.inf, -math.inf)}, {}, {})
    data = bytes(codecs.encode_telemetry(tel, 10))
    text = codecs.deserialize(data, "std_msgs/msg/String").data  # rosbags reads it as a std_msgs/String
    assert bytes(codecs.serialize(codecs._types()["std_msgs/msg/String"](data=text), "std_msgs/msg/String")) == data
    doc = codecs.decode_telemetry(data)
    assert [doc["nodes"][f"n{i}"] for i in range(len(values))] == values  # bit for bit, as in one process
    assert doc["peaks"]["p"] == [None, None]  # strict JSON: no Infinity token
    bad = codecs.serialize(codecs._types()["std_msgs/msg/String"](data='{"time": NaN'), "std_msgs/msg/String")
    with pytest.raises(Rejected, match="decode_error"):
        codecs.decode_telemetry(bytes(bad))


def test_stamp_attachment():
    assert unpack_stamp(None) is None
    import zenoh

    assert unpack_stamp(zenoh.ZBytes(pack_stamp(-5))) == -5
    with pytest.raises(Rejected, match="bad_attachment"):
        unpack_stamp(zenoh.ZBytes(b"123"))


def test_controller_registry():
    assert "idle" in available_controllers()
    idle = make_controller("idle", seed=3)  # seed is dropped for factories that do not take it
    assert isinstance(idle, IdleController)
    scripted = make_controller("scripted_controller:ScriptedController", seed=5, gain=1.0)
    assert scripted.seed == 5 and scripted.gain == 1.0
    register_controller("test-scripted", lambda **kw: make_controller("scripted_controller:ScriptedController", **kw))
    assert make_controller("test-scripted", seed=2).seed == 2
    with pytest.raises(ValueError):
        register_controller("idle", IdleController)
    with pytest.raises(KeyError, match="unknown controller"):
        make_controller("nope")
    with pytest.raises(ValueError, match="unknown mode"):
        idle.set_mode("dance")


def test_warm_up_builds_every_topics_serialisers_ahead_of_use():
    # rosbags generates them on first use, ~0.1 s holding the GIL: in a node's control loop that stalled a period.
    cache = codecs.typestore().cache
    cache.clear()  # as in a fresh process (other tests have filled it)
    codecs.warm_up()
    assert {t.msgtype for t in keys.TOPICS} <= set(cache)
