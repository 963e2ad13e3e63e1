"""Two lockstep runs with the same seed give identical trajectories; a different seed gives a different one."""

from __future__ import annotations

import numpy as np
import rostypes
from conftest import free_port, wait_until

from bridge.keys import Keys

KEYS = Keys("caren")
STEPS = 120


def _run(procs, probe_factory, seed: int) -> dict[int, np.ndarray]:
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port)
    joints = probe.record(KEYS.joint_states, rostypes.decode("sensor_msgs/msg/JointState"))
    poses = probe.record(KEYS.hand_pose, rostypes.decode("geometry_msgs/msg/PoseStamped"))
    body = procs.body(body_port, "lockstep", "--steps", str(STEPS), seed=seed)
    # The body repeats observation 0 until a brain answers: start the brain once the probe sees it, so the probe
    # records the whole trajectory from the first period.
    wait_until(lambda: len(joints) > 0 and len(poses) > 0, 30, "the first observation", [body])
    brain = procs.brain(brain_port, body_port, "lockstep", seed=seed)
    body.popen.wait(60)
    assert body.popen.returncode == 0, body.log()[-3000:]
    brain.stop()
    # The body has published every period; the probe may still be receiving the last ones. Copy the joint states
    # first: each one's pose was published before it on the same lane, so it is in the copy of the poses taken next.
    last = STEPS * 10_000_000
    wait_until(lambda: any(rostypes.stamp_ns(m) == last for _, m in list(joints)), 10, "the last period", [])
    joints, poses = list(joints), list(poses)
    trajectory: dict[int, np.ndarray] = {}
    hands = {rostypes.stamp_ns(m): m.pose.position for _, m in poses}
    for _, m in joints:
        stamp = rostypes.stamp_ns(m)
        p = hands[stamp]
        row = np.concatenate([np.asarray(m.position), [p.x, p.y, p.z]])
        if stamp in trajectory:  # a repeated observation must repeat exactly
            assert np.array_equal(trajectory[stamp], row)
        trajectory[stamp] = row
    return trajectory


def test_same_seed_same_trajectory(procs, probe_factory):
    a = _run(procs, probe_factory, seed=3)
    b = _run(procs, probe_factory, seed=3)
    assert len(a) == STEPS + 1, f"expected every period 0..{STEPS}, got {len(a)}"
    assert sorted(a) == sorted(b)
    stack_a = np.array([a[k] for k in sorted(a)])
    stack_b = np.array([b[k] for k in sorted(b)])
    assert np.array_equal(stack_a, stack_b)
    assert np.ptp(stack_a[:, -3:], axis=0).max() > 0.01, "the hand should have moved"
    c = _run(procs, probe_factory, seed=4)
    stack_c = np.array([c[k] for k in sorted(c)])
    assert not np.array_equal(stack_a, stack_c), "a different seed should change the (jittered) trajectory"
