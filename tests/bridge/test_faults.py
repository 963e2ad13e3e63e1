"""Faults: a body that dies and comes back, a brain that dies or freezes, and a process that publishes garbage."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import rostypes
from conftest import HERE, ROOT, env, free_port, wait_until

from bridge.keys import Keys

KEYS = Keys("caren")


def _latest_status(diags, name: str) -> dict[str, str] | None:
    for _, arr in reversed(diags):
        if isinstance(arr, Exception):
            continue
        for status in arr.status:
            if status.name == name:
                return {kv.key: kv.value for kv in status.values}
    return None


def _clock_s(clocks) -> float:
    if not clocks:
        return -1.0
    c = clocks[-1][1]
    return c.clock.sec + c.clock.nanosec * 1e-9


def test_body_killed_and_restarted_brain_survives_and_resumes(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    clocks = probe.record(KEYS.clock, rostypes.decode("rosgraph_msgs/msg/Clock"))
    diags = probe.record(KEYS.diagnostics, rostypes.decode("diagnostic_msgs/msg/DiagnosticArray"))
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")
    wait_until(lambda: _clock_s(clocks) > 0.3, 30, "lockstep running", [body, brain])

    body.kill()  # SIGKILL: no goodbye, the brain learns it from the liveliness token / the closed link
    t_kill = time.monotonic()
    wait_until(lambda: (_latest_status(diags, "lookreach/brain") or {}).get("paused") == "true", 5,
               "the brain to pause", [brain])
    assert time.monotonic() - t_kill < 2.0
    steps_paused = int(_latest_status(diags, "lookreach/brain")["steps"])
    time.sleep(0.5)
    assert brain.alive()
    assert int(_latest_status(diags, "lookreach/brain")["steps"]) == steps_paused, "a paused brain must not step"

    clocks.clear()
    body2 = procs.body(body_port, "lockstep")
    # The new body starts at t = 0 again and only advances if the surviving brain answers it.
    wait_until(lambda: 0 <= _clock_s(clocks) and _clock_s(clocks) > 0.3, 30, "the new body to advance",
               [body2, brain])
    wait_until(lambda: (_latest_status(diags, "lookreach/brain") or {}).get("paused") == "false", 5, "resume",
               [brain])
    assert int(_latest_status(diags, "lookreach/brain")["steps"]) > steps_paused
    assert brain.alive() and body2.alive()


def _rest_time(joints, t_event: float, tol: float = 1e-2, hold: float = 0.3) -> float:
    """Seconds from t_event until every joint velocity stays below tol [rad/s] for ``hold`` seconds."""
    after = [(t, np.abs(np.asarray(m.velocity)).max()) for t, m in joints if t >= t_event]
    for i, (t, _) in enumerate(after):
        window = [v for tt, v in after[i:] if tt <= t + hold]
        if after[-1][0] >= t + hold and max(window) < tol:
            return t - t_event
    raise AssertionError(f"the arm never came to rest; last speeds {[round(v, 4) for _, v in after[-5:]]}")


def _moving_realtime(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port)
    joints = probe.record(KEYS.joint_states, rostypes.decode("sensor_msgs/msg/JointState"))
    body = procs.body(body_port, "realtime")
    brain = procs.brain(brain_port, body_port, "realtime")

    def moving() -> bool:
        return len(joints) > 10 and np.abs(np.asarray(joints[-1][1].velocity)).max() > 0.1

    wait_until(moving, 30, "the brain to move the arm", [body, brain])
    time.sleep(0.3)
    return body, brain, joints


def test_brain_killed_body_rests_within_250ms(procs, probe_factory):
    body, brain, joints = _moving_realtime(procs, probe_factory)
    brain.kill()
    t_kill = time.monotonic()
    time.sleep(0.8)
    rest = _rest_time(joints, t_kill)
    print(f"rest after kill {rest*1e3:.0f} ms")
    assert rest <= 0.25, f"at rest only {rest * 1e3:.0f} ms after the brain died"
    assert body.alive()


def test_frozen_brain_body_rests_within_250ms(procs, probe_factory):
    # A frozen brain keeps its liveliness token (until the link lease runs out): the 200 ms command timeout acts.
    body, brain, joints = _moving_realtime(procs, probe_factory)
    os.kill(brain.popen.pid, signal.SIGSTOP)
    t_stop = time.monotonic()
    try:
        time.sleep(0.8)
        rest = _rest_time(joints, t_stop)
    finally:
        os.kill(brain.popen.pid, signal.SIGCONT)
    print(f"rest after freeze {rest*1e3:.0f} ms")
    assert 0.15 <= rest <= 0.25, f"at rest {rest * 1e3:.0f} ms after the brain froze (timeout is 200 ms)"
    assert body.alive()


def test_garbage_on_every_key_is_rejected_counted_and_harmless(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    clocks = probe.record(KEYS.clock, rostypes.decode("rosgraph_msgs/msg/Clock"))
    diags = probe.record(KEYS.diagnostics, rostypes.decode("diagnostic_msgs/msg/DiagnosticArray"))
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")
    wait_until(lambda: _clock_s(clocks) > 0.2, 30, "lockstep running", [body, brain])

    rounds = 5
    garbage = subprocess.run(
        [sys.executable, str(HERE / "garbage_publisher.py"), "caren", str(rounds),
         f"tcp/127.0.0.1:{body_port}", f"tcp/127.0.0.1:{brain_port}"],
        capture_output=True, text=True, env=env(), cwd=ROOT, timeout=60,
    )
    assert garbage.returncode == 0, garbage.stderr
    report = json.loads(garbage.stdout)
    assert report["control_error_replies"] == 5
    sent = report["sent"]
    print(sent)

    t_after = _clock_s(clocks)
    time.sleep(1.2)  # two diagnostics periods
    assert body.alive() and brain.alive()
    assert _clock_s(clocks) > t_after + 0.1, "lockstep must keep running through the garbage"

    body_diag = _latest_status(diags, "lookreach/body")
    brain_diag = _latest_status(diags, "lookreach/brain")
    consumers = {
        "head_controller/commands": body_diag,
        "servo_node/delta_twist_cmds": body_diag,
        "control/scene/add": body_diag,
        "control/scene/move": body_diag,
        "control/scene/remove": body_diag,
        "camera/camera_info": brain_diag,
        "joint_states": brain_diag,
        "hand/pose": brain_diag,
        "control/brain/mode": brain_diag,
        "control/brain/maps/save": brain_diag,
        "camera/image_raw": brain_diag,
    }
    for suffix, reasons in sent.items():
        diag = consumers[suffix]
        for reason, count in reasons.items():
            got = int(diag.get(f"rejected/{suffix}:{reason}", 0))
            if suffix == "camera/image_raw":
                # latest-only: a garbage frame overwritten by a newer one before it was looked at is dropped, not
                # rejected; at least one of each kind must have been seen and counted
                assert 1 <= got <= count, (suffix, reason, got, count)
            else:
                assert got == count, f"{suffix}:{reason}: {got} counted, {count} sent"
    # nothing but the garbage was rejected (the real body's own messages all passed)
    expected_total = sum(sum(r.values()) for s, r in sent.items() if consumers[s] is body_diag)
    assert int(body_diag["rejected_total"]) == expected_total
    for proc in (body, brain):
        assert "Traceback" not in proc.log()
