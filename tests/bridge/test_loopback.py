"""A body and a brain process in lockstep over loopback; an independent subscriber decodes every topic with rosbags."""

from __future__ import annotations

import json

import numpy as np
from conftest import free_port, wait_until

from bridge.keys import TOPICS, Keys


def test_every_topic_decodes_with_rosbags(procs, probe_factory, rosbags_store):
    body_port, brain_port = free_port(), free_port()
    keys = Keys("caren")
    probe = probe_factory(body_port, brain_port)
    received = {
        t.suffix: probe.record(keys.of(t), lambda raw, t=t: rosbags_store.deserialize_cdr(raw, t.msgtype))
        for t in TOPICS
    }
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")

    def enough() -> bool:
        return all(len(v) >= 3 for v in received.values())

    wait_until(enough, 30, "samples on every topic", [body, brain])
    # One copy of every list at one moment: the probe keeps recording while the test reads.
    received = {suffix: list(samples) for suffix, samples in received.items()}
    for suffix, samples in received.items():
        errors = [v for _, v in samples if isinstance(v, Exception)]
        assert not errors, f"{suffix}: {errors[:3]}"

    def last(suffix):
        return received[suffix][-1][1]

    img, info = last("camera/image_raw"), last("camera/camera_info")
    assert img.encoding == "rgb8" and img.step == 3 * img.width and len(img.data) == img.height * img.step
    assert (img.width, img.height) == (info.width, info.height)
    assert info.k[0] > 0 and info.k[8] == 1.0
    js = last("joint_states")
    assert list(js.name) == ["head_pan", "head_tilt"] + [f"lwr_joint_{i}" for i in range(1, 8)]
    assert len(js.position) == 9 and np.all(np.isfinite(js.position))
    assert last("hand/pose").header.frame_id == "base_link"
    assert last("servo_node/delta_twist_cmds").header.frame_id == "base_link"
    assert len(last("head_controller/commands").data) == 2
    doc = json.loads(last("brain/telemetry").data)
    assert {"stamp_ns", "time", "nodes", "peaks", "gates", "step", "mode"} <= set(doc)
    assert doc["nodes"]["reach.intention"] == 1.0
    names = {s.name for _, arr in received["diagnostics"] for s in arr.status}
    assert names == {"lookreach/body", "lookreach/brain"}

    # Lockstep: the clock advances exactly one control period per step, never skipping one.
    clocks = sorted({c.clock.sec * 10**9 + c.clock.nanosec for _, c in received["clock"]})
    steps = np.diff(clocks)
    assert len(steps) > 3 and np.all(steps == steps[0]) and steps[0] == 10_000_000

    # Each twist answers an observation stamp the body published (the probe may have joined a few periods late, and
    # the answer to the newest observation can reach it before that observation's joint states).
    js_stamps = {m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in received["joint_states"]}
    tw_stamps = {
        m.header.stamp.sec * 10**9 + m.header.stamp.nanosec for _, m in received["servo_node/delta_twist_cmds"]
    }
    tw_stamps = {s for s in tw_stamps if min(js_stamps) <= s <= max(js_stamps)}
    assert tw_stamps and tw_stamps <= js_stamps
    assert body.alive() and brain.alive()


def test_a_lockstep_run_leaves_no_shared_memory_behind(procs, probe_factory):
    """Zenoh's shared-memory transport is off (bridge.session.SessionConfig.shared_memory): the images of a lockstep
    run travel over the loopback link, and no segment of this run stays in /dev/shm after its processes ended."""
    from pathlib import Path

    from bridge.session import SessionConfig

    assert SessionConfig().zenoh_config().get_json("transport/shared_memory/enabled") == "false"
    shm = Path("/dev/shm")
    before = {p.name for p in shm.glob("*.zenoh")} if shm.is_dir() else set()
    body_port, brain_port = free_port(), free_port()
    keys = Keys("caren")
    probe = probe_factory(body_port, brain_port)
    images = probe.record(keys.of(next(t for t in TOPICS if t.suffix == "camera/image_raw")), lambda raw: len(raw))
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")
    wait_until(lambda: len(images) >= 20, 30, "20 camera images", [body, brain])
    for proc in (brain, body):
        proc.stop()
    after = {p.name for p in shm.glob("*.zenoh")} if shm.is_dir() else set()
    assert after <= before, f"left in /dev/shm: {sorted(after - before)}"
