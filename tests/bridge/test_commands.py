"""Free-running body, no brain: commands published by the test process move the hand and the head."""

from __future__ import annotations

import time

import numpy as np
import rostypes
from conftest import free_port, wait_until

from body import BodyConfig
from bridge.keys import Keys

KEYS = Keys("caren")


def _drive(probe, key: str, payload: bytes, seconds: float, rate: float = 50.0) -> None:
    pub = probe.session.declare_publisher(key)
    try:
        end = time.monotonic() + seconds
        while time.monotonic() < end:
            pub.put(payload)
            time.sleep(1.0 / rate)
    finally:
        pub.undeclare()


def _latest(samples):
    return samples[-1][1]


def test_twist_moves_hand_in_its_direction_and_head_command_moves_head(procs, probe_factory):
    port = free_port()
    probe = probe_factory(port)
    poses = probe.record(KEYS.hand_pose, rostypes.decode("geometry_msgs/msg/PoseStamped"))
    joints = probe.record(KEYS.joint_states, rostypes.decode("sensor_msgs/msg/JointState"))
    body = procs.body(port, "realtime")
    wait_until(lambda: len(poses) > 5 and len(joints) > 5, 30, "body state", [body])

    def hand() -> np.ndarray:
        p = _latest(poses).pose.position
        return np.array([p.x, p.y, p.z])

    for direction in (np.array([1.0, 0.0, 0.0]), np.array([0.0, -1.0, 0.0]), np.array([0.0, 0.0, 1.0])):
        start = hand()
        _drive(probe, KEYS.hand_twist, rostypes.twist(0.05 * direction), 0.6)
        time.sleep(0.3)  # the command goes stale (200 ms) and the hand stops
        moved = hand() - start
        assert np.linalg.norm(moved) > 0.01, f"hand moved only {moved} for {direction}"
        cosine = moved @ direction / np.linalg.norm(moved)
        assert cosine > 0.9, f"hand moved {moved} for command direction {direction}"
        # and it stopped once the command went stale (in the table plane: with vz = 0 the real body brings the hand
        # back to its holding height on purpose)
        settled = hand()
        time.sleep(0.2)
        assert np.linalg.norm((hand() - settled)[:2]) < 2e-3

    q0 = np.asarray(_latest(joints).position[:2]).copy()
    _drive(probe, KEYS.head_command, rostypes.head([0.5, -0.3]), 0.5)
    dq = np.asarray(_latest(joints).position[:2]) - q0
    assert dq[0] > 0.1 and dq[1] < -0.06, f"head moved {dq} for command (+0.5, -0.3) rad/s over 0.5 s"

    # A jump to 3 m/s: the body follows at most max_hand_speed, reached as a ramp, and says so in its diagnostics.
    diags = probe.record(KEYS.diagnostics, rostypes.decode("diagnostic_msgs/msg/DiagnosticArray"))
    start = hand()
    _drive(probe, KEYS.hand_twist, rostypes.twist([-3.0, 0.0, 0.0]), 0.3)
    time.sleep(0.3)  # stale after 0.2 s: the hand has stopped
    # at most max_hand_speed for the 0.3 s of commands and the 0.2 s until they went stale, with 0.1 s to spare for
    # a late delivery (unclamped: 0.4 m, to the reference box's side)
    assert 0.01 < start[0] - hand()[0] < 0.6 * BodyConfig().max_hand_speed

    def body_counts() -> dict[str, str]:
        for _, arr in reversed(diags):
            for status in getattr(arr, "status", ()):
                if status.name == "lookreach/body":
                    return {kv.key: kv.value for kv in status.values}
        return {}

    wait_until(lambda: int(body_counts().get("body/hand_speed", 0)) > 0, 3, "clamp counts in diagnostics", [body])
    assert int(body_counts().get("body/hand_accel", 0)) > 0
    assert body.alive()
