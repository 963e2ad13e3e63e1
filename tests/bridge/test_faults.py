"""Faults: a body that dies and comes back, a brain that dies or freezes, and a process that publishes garbage."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time

import numpy as np
import pytest
import rostypes
from conftest import HERE, ROOT, env, free_port, real_body_available, wait_until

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
    wait_until(
        lambda: (_latest_status(diags, "lookreach/brain") or {}).get("paused") == "true",
        5,
        "the brain to pause",
        [brain],
    )
    assert time.monotonic() - t_kill < 2.0
    steps_paused = int(_latest_status(diags, "lookreach/brain")["steps"])
    time.sleep(0.5)
    assert brain.alive()
    assert int(_latest_status(diags, "lookreach/brain")["steps"]) == steps_paused, "a paused brain must not step"

    clocks.clear()
    body2 = procs.body(body_port, "lockstep")
    # The new body starts at t = 0 again and only advances if the surviving brain answers it.
    wait_until(lambda: 0 <= _clock_s(clocks) and _clock_s(clocks) > 0.3, 30, "the new body to advance", [body2, brain])
    wait_until(lambda: (_latest_status(diags, "lookreach/brain") or {}).get("paused") == "false", 5, "resume", [brain])
    # The diagnostics that report the resume can be published before the first step after it: wait for a later one.
    wait_until(
        lambda: int(_latest_status(diags, "lookreach/brain")["steps"]) > steps_paused,
        5,
        "the resumed brain to step",
        [brain, body2],
    )
    assert brain.alive() and body2.alive()


def _speeds(joints, poses, t_event: float) -> list[tuple[float, float, float, float]]:
    """(receipt time - t_event, max head speed, max arm joint speed, hand speed) of every period after t_event."""
    hands = {
        rostypes.stamp_ns(m): np.array([m.pose.position.x, m.pose.position.y, m.pose.position.z])
        for _, m in list(poses)
    }
    out, prev = [], None
    for t, m in list(joints):
        stamp = rostypes.stamp_ns(m)
        if stamp not in hands:
            continue
        if prev is not None and t >= t_event and stamp > prev[0]:
            hand_speed = np.linalg.norm(hands[stamp] - prev[1]) / ((stamp - prev[0]) * 1e-9)
            v = np.abs(np.asarray(m.velocity))
            out.append((t - t_event, v[:2].max(), v[2:].max(), hand_speed))
        prev = (stamp, hands[stamp])
    return out


def _rest_time(speeds, column: int, tol: float, hold: float = 0.3) -> float:
    """Seconds after the event from which ``column`` of ``speeds`` stays below ``tol`` for ``hold`` seconds."""
    for i, row in enumerate(speeds):
        window = [r[column] for r in speeds[i:] if r[0] <= row[0] + hold]
        if speeds[-1][0] >= row[0] + hold and max(window) < tol:
            return row[0]
    raise AssertionError(f"never at rest (column {column}); last {[round(r[column], 4) for r in speeds[-5:]]}")


def _moving_realtime(procs, probe_factory, standin: bool):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port)
    joints = probe.record(KEYS.joint_states, rostypes.decode("sensor_msgs/msg/JointState"))
    poses = probe.record(KEYS.hand_pose, rostypes.decode("geometry_msgs/msg/PoseStamped"))
    body = procs.body(body_port, "realtime", standin=standin)
    brain = procs.brain(brain_port, body_port, "realtime")

    def moving() -> bool:
        return len(joints) > 10 and np.abs(np.asarray(joints[-1][1].velocity)).max() > 0.1

    wait_until(moving, 30, "the brain to move the arm", [body, brain])
    time.sleep(0.3)
    return body, brain, joints, poses


BODIES = [pytest.param(True, id="standin")]
if real_body_available():
    BODIES.append(pytest.param(False, id="real"))


def _check_rest(speeds, standin: bool, lower: float = 0.0, settle: float = 0.0) -> None:
    before = [r for r in speeds if r[0] < 0.0]
    assert not before
    if standin:
        # The kinematic stand-in follows its command exactly: rest means the bus delivered "stop".
        rest = max(_rest_time(speeds, 1, 1e-2), _rest_time(speeds, 2, 1e-2))  # (its hand pose carries noise)
        assert lower <= rest <= 0.25, f"at rest {rest * 1e3:.0f} ms after the event"
    else:
        # The simulated arm is a PD-servoed multibody: after a stop it rings down over a few hundred ms (body
        # dynamics). The head must be still within 250 ms; the hand must have slowed down to a creep.
        head = _rest_time(speeds, 1, 1e-2)
        assert lower <= head <= 0.25 + settle, f"head at rest {head * 1e3:.0f} ms after the event"
        hand = _rest_time(speeds, 3, 0.05, hold=0.2)
        assert hand <= 0.6, f"hand below 5 cm/s only {hand * 1e3:.0f} ms after the event"


@pytest.mark.parametrize("standin", BODIES)
def test_brain_killed_body_rests_within_250ms(procs, probe_factory, standin):
    body, brain, joints, poses = _moving_realtime(procs, probe_factory, standin)
    brain.kill()
    t_kill = time.monotonic()
    time.sleep(0.9)
    _check_rest(_speeds(joints, poses, t_kill), standin)
    assert body.alive()


@pytest.mark.parametrize("standin", BODIES)
def test_frozen_brain_body_rests_within_250ms(procs, probe_factory, standin):
    # A frozen brain keeps its liveliness token (until the link lease runs out): the 200 ms command timeout acts.
    body, brain, joints, poses = _moving_realtime(procs, probe_factory, standin)
    os.kill(brain.popen.pid, signal.SIGSTOP)
    t_stop = time.monotonic()
    try:
        time.sleep(0.9)
    finally:
        os.kill(brain.popen.pid, signal.SIGCONT)
    # The stop starts only when the 200 ms timeout expires; the servoed head of the real body then needs ~0.1 s to
    # ring down below 0.01 rad/s, so it gets that much on top of the 250 ms.
    _check_rest(_speeds(joints, poses, t_stop), standin, lower=0.15, settle=0.0 if standin else 0.1)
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
        [
            sys.executable,
            str(HERE / "garbage_publisher.py"),
            "caren",
            str(rounds),
            f"tcp/127.0.0.1:{body_port}",
            f"tcp/127.0.0.1:{brain_port}",
        ],
        capture_output=True,
        text=True,
        env=env(),
        cwd=ROOT,
        timeout=60,
    )
    assert garbage.returncode == 0, garbage.stderr
    report = json.loads(garbage.stdout)
    assert report["control_error_replies"] == 5
    sent = report["sent"]
    print(sent)

    t_after = _clock_s(clocks)
    body_of = {"head_controller/commands", "servo_node/delta_twist_cmds"} | {s for s in sent if "scene/" in s}

    def mismatches() -> list[str]:
        """What the latest diagnostics of both nodes do not count as sent (diagnostics come every 0.5 s on a lane
        that may drop one, so the test waits for a pair that has caught up)."""
        diag = {"body": _latest_status(diags, "lookreach/body"), "brain": _latest_status(diags, "lookreach/brain")}
        if None in diag.values():
            return ["no diagnostics yet"]
        wrong = []
        for suffix, reasons in sent.items():
            values = diag["body" if suffix in body_of else "brain"]
            for reason, count in reasons.items():
                got = int(values.get(f"rejected/{suffix}:{reason}", 0))
                # camera/image_raw is latest-only: a garbage frame overwritten by a newer one before it was looked
                # at is dropped, not rejected; at least one of each kind must have been seen and counted
                ok = 1 <= got <= count if suffix == "camera/image_raw" else got == count
                if not ok:
                    wrong.append(f"{suffix}:{reason}: {got} counted, {count} sent")
        # nothing but the garbage was rejected (the real body's own messages all passed)
        total = sum(sum(r.values()) for s, r in sent.items() if s in body_of)
        if int(diag["body"]["rejected_total"]) != total:
            wrong.append(f"body rejected_total {diag['body']['rejected_total']}, {total} sent to it")
        return wrong

    wait_until(lambda: not mismatches(), 10, "diagnostics counting every rejection", [body, brain])
    wait_until(lambda: _clock_s(clocks) > t_after + 0.1, 10, "lockstep running on through the garbage", [body, brain])
    assert body.alive() and brain.alive()
    for proc in (body, brain):
        assert "Traceback" not in proc.log()
