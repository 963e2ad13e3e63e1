"""Messages built with rosbags directly (not bridge.codecs), the way an outside ROS 2 sender would build them."""

from __future__ import annotations

import numpy as np
from rosbags.typesys import Stores, get_typestore

TS = get_typestore(Stores.ROS2_JAZZY)
T = TS.types


def header(ns: int = 0, frame: str = "base_link"):
    return T["std_msgs/msg/Header"](
        stamp=T["builtin_interfaces/msg/Time"](sec=ns // 10**9, nanosec=ns % 10**9), frame_id=frame
    )


def twist(v, ns: int = 0, frame: str = "base_link") -> bytes:
    vec = T["geometry_msgs/msg/Vector3"]
    msg = T["geometry_msgs/msg/TwistStamped"](
        header=header(ns, frame),
        twist=T["geometry_msgs/msg/Twist"](linear=vec(x=v[0], y=v[1], z=v[2]), angular=vec(x=0.0, y=0.0, z=0.0)),
    )
    return bytes(TS.serialize_cdr(msg, "geometry_msgs/msg/TwistStamped"))


def head(values) -> bytes:
    msg = T["std_msgs/msg/Float64MultiArray"](
        layout=T["std_msgs/msg/MultiArrayLayout"](dim=[], data_offset=0), data=np.asarray(values, dtype=float)
    )
    return bytes(TS.serialize_cdr(msg, "std_msgs/msg/Float64MultiArray"))


def stamp_ns(msg) -> int:
    return msg.header.stamp.sec * 10**9 + msg.header.stamp.nanosec


def decode(typename: str):
    return lambda raw: TS.deserialize_cdr(raw, typename)
