"""A hostile third process: publishes malformed messages on every key of the contract and sends bad control
requests, then prints a JSON summary {key suffix: {expected reason: count sent}} on stdout.

usage: python garbage_publisher.py NS ROUNDS ENDPOINT [ENDPOINT ...]
"""

from __future__ import annotations

import json
import sys
import time
from collections import defaultdict

import numpy as np
import rostypes
import zenoh

T, TS = rostypes.T, rostypes.TS
ARM = [f"lwr_joint_{i}" for i in range(1, 8)]
NAMES = ["head_pan", "head_tilt", *ARM]


def ser(msg, typename: str) -> bytes:
    return bytes(TS.serialize_cdr(msg, typename))


def image(w: int, h: int, encoding: str = "rgb8", data_len: int | None = None) -> bytes:
    n = w * h * 3 if data_len is None else data_len
    msg = T["sensor_msgs/msg/Image"](
        header=rostypes.header(0, "camera_optical_frame"),
        height=h,
        width=w,
        encoding=encoding,
        is_bigendian=0,
        step=3 * w,
        data=np.zeros(n, np.uint8),
    )
    return ser(msg, "sensor_msgs/msg/Image")


def camera_info(k) -> bytes:
    msg = T["sensor_msgs/msg/CameraInfo"](
        header=rostypes.header(0, "camera_optical_frame"),
        height=240,
        width=320,
        distortion_model="plumb_bob",
        d=np.zeros(5),
        k=np.asarray(k, float),
        r=np.eye(3).ravel(),
        p=np.zeros(12),
        binning_x=0,
        binning_y=0,
        roi=T["sensor_msgs/msg/RegionOfInterest"](x_offset=0, y_offset=0, height=0, width=0, do_rectify=False),
    )
    return ser(msg, "sensor_msgs/msg/CameraInfo")


def joint_state(names, pos) -> bytes:
    msg = T["sensor_msgs/msg/JointState"](
        header=rostypes.header(0, ""),
        name=list(names),
        position=np.asarray(pos, float),
        velocity=np.empty(0),
        effort=np.empty(0),
    )
    return ser(msg, "sensor_msgs/msg/JointState")


def pose(xyz, frame="base_link") -> bytes:
    msg = T["geometry_msgs/msg/PoseStamped"](
        header=rostypes.header(0, frame),
        pose=T["geometry_msgs/msg/Pose"](
            position=T["geometry_msgs/msg/Point"](x=xyz[0], y=xyz[1], z=xyz[2]),
            orientation=T["geometry_msgs/msg/Quaternion"](x=0.0, y=0.0, z=0.0, w=1.0),
        ),
    )
    return ser(msg, "geometry_msgs/msg/PoseStamped")


def clock() -> bytes:
    return ser(
        T["rosgraph_msgs/msg/Clock"](clock=T["builtin_interfaces/msg/Time"](sec=1, nanosec=0)),
        "rosgraph_msgs/msg/Clock",
    )


NAN = float("nan")
RNG = np.random.default_rng(0)
GARBAGE = bytes(RNG.integers(0, 256, 64, dtype=np.uint8))

# (key suffix, payload, encoding or None, expected reason)
CASES = [
    ("camera/image_raw", GARBAGE, None, "decode_error"),
    ("camera/image_raw", clock(), None, "decode_error"),
    ("camera/image_raw", joint_state(NAMES, np.zeros(9)), "application/cdr;sensor_msgs/msg/JointState", "wrong_type"),
    ("camera/image_raw", image(100, 80), None, "wrong_size"),
    ("camera/image_raw", image(320, 240, data_len=1000), None, "wrong_size"),
    ("camera/image_raw", image(320, 240, encoding="mono16"), None, "unsupported_encoding"),
    ("camera/camera_info", GARBAGE, None, "decode_error"),
    ("camera/camera_info", camera_info([NAN, 0, 160, 0, 277, 120, 0, 0, 1]), None, "non_finite"),
    ("camera/camera_info", camera_info([-5, 0, 160, 0, 277, 120, 0, 0, 1]), None, "out_of_range"),
    ("joint_states", GARBAGE, None, "decode_error"),
    ("joint_states", pose([0.1, 0.2, 0.3]), None, "decode_error"),
    ("joint_states", joint_state(NAMES, [NAN] * 9), None, "non_finite"),
    ("joint_states", joint_state(NAMES, np.zeros(5)), None, "wrong_length"),
    ("joint_states", joint_state(NAMES[:4], np.zeros(4)), None, "missing_joint"),
    ("joint_states", joint_state([*NAMES, "head_pan"], np.zeros(10)), None, "duplicate_joint"),
    ("joint_states", b"", None, "decode_error"),
    ("hand/pose", GARBAGE, None, "decode_error"),
    ("hand/pose", pose([NAN, 0.0, 0.0]), None, "non_finite"),
    ("hand/pose", pose([0.1, 0.2, 0.3], frame="world"), None, "wrong_frame"),
    ("hand/pose", pose([0.1, 0.2, 0.3]), "text/plain", "wrong_encoding"),
    ("head_controller/commands", GARBAGE, None, "decode_error"),
    ("head_controller/commands", rostypes.head([NAN, 0.0]), None, "non_finite"),
    ("head_controller/commands", rostypes.head([0.1, 0.2, 0.3]), None, "wrong_length"),
    ("head_controller/commands", rostypes.head([1e6, 0.0]), None, "out_of_range"),
    ("head_controller/commands", rostypes.twist([0.0, 0.0, 0.0]), None, "decode_error"),
    ("servo_node/delta_twist_cmds", GARBAGE, None, "decode_error"),
    ("servo_node/delta_twist_cmds", rostypes.twist([NAN, 0.0, 0.0]), None, "non_finite"),
    ("servo_node/delta_twist_cmds", rostypes.twist([0.1, 0.0, 0.0], frame="tool0"), None, "wrong_frame"),
    ("servo_node/delta_twist_cmds", rostypes.head([0.1, 0.2]), None, "decode_error"),
    (
        "servo_node/delta_twist_cmds",
        rostypes.twist([0.0, 0.0, 0.0]),
        "application/cdr;std_msgs/msg/String",
        "wrong_type",
    ),
    # keys no node consumes: must simply not hurt anyone
    ("clock", GARBAGE, None, None),
    ("brain/telemetry", GARBAGE, None, None),
    ("diagnostics", GARBAGE, None, None),
]

CONTROL = [
    ("control/scene/add", b"not json"),
    ("control/scene/move", json.dumps({"name": 5}).encode()),
    ("control/scene/remove", json.dumps([1, 2]).encode()),
    ("control/brain/mode", json.dumps({"mode": "dance"}).encode()),
    ("control/brain/maps/save", json.dumps({"path": 3}).encode()),
]


def main() -> int:
    ns, rounds, endpoints = sys.argv[1], int(sys.argv[2]), sys.argv[3:]
    conf = zenoh.Config()
    conf.insert_json5("mode", '"peer"')
    conf.insert_json5("scouting/multicast/enabled", "false")
    conf.insert_json5("connect/endpoints", json.dumps(endpoints))
    sent: dict[str, dict[str, int]] = defaultdict(lambda: defaultdict(int))
    with zenoh.open(conf) as s:
        time.sleep(0.5)  # let the subscriptions of both nodes reach us
        for _ in range(rounds):
            for suffix, payload, encoding, reason in CASES:
                kwargs = {"encoding": encoding} if encoding else {}
                s.put(f"{ns}/{suffix}", payload, **kwargs)
                if reason:
                    sent[suffix][reason] += 1
                time.sleep(0.002)
        errors = 0
        for suffix, payload in CONTROL:
            for reply in s.get(f"{ns}/{suffix}", payload=payload, timeout=5.0):
                errors += reply.err is not None
            sent[suffix]["bad_request"] += 1
        time.sleep(0.3)
    json.dump({"sent": sent, "control_error_replies": errors}, sys.stdout)
    return 0


if __name__ == "__main__":
    sys.exit(main())
