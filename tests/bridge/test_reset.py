"""``control/body/reset`` and ``control/brain/reset`` over the bus: the hand goes back to the initial posture, lockstep
goes on from the reset observation, and malformed requests are refused and counted."""

from __future__ import annotations

import time

import numpy as np
import pytest
from conftest import free_port, real_body_available, wait_until

from bridge import codecs, keys
from bridge.control import ControlError, request

KEYS = keys.Keys("caren")


def _ask(probe, suffix: str, payload=None) -> dict:
    return request(probe.session, KEYS.sub(suffix), payload, timeout=10.0)


def _up(probe, suffix: str) -> bool:
    try:
        return _ask(probe, suffix)["ok"]
    except ControlError:
        return False


def _initial() -> tuple[np.ndarray, np.ndarray]:
    if real_body_available():
        from body import BodyConfig

        cfg = BodyConfig()
        return np.array(cfg.initial_hand), np.array(cfg.initial_head)
    return np.array([0.5, 0.0]), np.zeros(2)  # the stand-in body's reset posture


def test_body_reset_returns_the_hand_and_lockstep_goes_on_from_the_reset_observation(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    poses = probe.record(KEYS.hand_pose, codecs.decode_pose)
    tele = probe.record(KEYS.telemetry, codecs.decode_telemetry)
    body = procs.body(body_port, "lockstep")
    brain = procs.brain(brain_port, body_port, "lockstep")  # the scripted controller drives the hand away
    both = [body, brain]
    wait_until(
        lambda: _up(probe, keys.CONTROL_BODY_STATUS) and _up(probe, keys.CONTROL_BRAIN_STATUS), 60, "both nodes", both
    )
    hand0, head0 = _initial()

    def moved() -> bool:  # and long enough after t = 0 that no message of the start is still on its way
        late = any(isinstance(doc, dict) and doc["time"] > 0.5 for _, doc in list(tele))
        # The probe's pose subscription may reach the body later than the brain's telemetry reaches the probe.
        return late and bool(poses) and np.hypot(*(poses[-1][1][1][:2] - hand0)) > 0.03

    wait_until(moved, 30, "the hand moving away from its initial position", both)

    t_req = time.monotonic()
    reply = _ask(probe, keys.CONTROL_BODY_RESET)
    elapsed = time.monotonic() - t_req
    assert reply["ok"] is True and reply["time"] == 0.0 and reply["mode"] == "lockstep"
    assert np.hypot(*(np.array(reply["hand"][:2]) - hand0)) < 0.01, reply
    assert np.allclose(reply["head"], head0, atol=1e-3), reply
    assert elapsed < 2.0

    # The lockstep loop runs on from the reset observation: telemetry from t = 0 on, period after period.
    def after() -> list[dict]:
        return [doc for at, doc in list(tele) if at >= t_req and isinstance(doc, dict)]

    def restarted() -> list[float]:
        times = [d["time"] for d in after()]
        return times[times.index(0.0) :] if 0.0 in times else []

    wait_until(lambda: len(restarted()) > 30, 30, "telemetry after the reset", both)
    times = restarted()
    # Period after period from 0: strictly increasing whole periods. Telemetry may be dropped under congestion (its
    # lane's policy), so a gap is allowed, but not many.
    periods = np.diff(times) / 0.01
    assert np.all(periods > 0.5) and np.allclose(periods, np.round(periods), atol=1e-4), times[:40]
    assert len(times) >= 0.9 * (round(times[-1] / 0.01) + 1), f"most periods missing: {times[:40]}"
    zero = [d for d in after() if d["time"] == 0.0]
    assert zero and zero[0]["stamp_ns"] == 0  # the brain answered the reset observation

    # The first pose stamped 0 that arrived after the request is the reset state; no older stamp follows it.
    stamps = [(stamp, pos) for at, (stamp, pos) in list(poses) if at >= t_req]
    first = next(i for i, (stamp, _) in enumerate(stamps) if stamp == 0)
    assert np.hypot(*(stamps[first][1][:2] - hand0)) < 0.01
    later = [stamp for stamp, _ in stamps[first:]]
    assert later == sorted(later), "an observation from before the reset was published after it"

    # The brain's reset: under its lock, between two steps; the loop keeps running.
    steps_before = _ask(probe, keys.CONTROL_BRAIN_STATUS)["steps"]
    out = _ask(probe, keys.CONTROL_BRAIN_RESET)
    assert out["ok"] is True and out["steps"] >= steps_before
    wait_until(
        lambda: _ask(probe, keys.CONTROL_BRAIN_STATUS)["steps"] > out["steps"] + 10,
        30,
        "brain steps after its reset",
        both,
    )

    # Malformed requests: refused with a clear error, counted, nothing reset.
    with pytest.raises(ControlError, match="takes no fields"):
        _ask(probe, keys.CONTROL_BODY_RESET, {"hand": [0.5, 0.0]})
    with pytest.raises(ControlError, match="must be a JSON object"):
        _ask(probe, keys.CONTROL_BODY_RESET, [1, 2])
    with pytest.raises(ControlError, match="takes no fields"):
        _ask(probe, keys.CONTROL_BRAIN_RESET, {"maps": False})
    status = _ask(probe, keys.CONTROL_BODY_STATUS)
    assert status["time"] > 0.1, "a refused reset must not reset the body"
    assert status["rejected"].get(f"{keys.CONTROL_BODY_RESET}:bad_request") == 2
    assert _ask(probe, keys.CONTROL_BRAIN_STATUS)["rejected"].get(f"{keys.CONTROL_BRAIN_RESET}:bad_request") == 1
    assert body.alive() and brain.alive()


def test_body_reset_in_real_time_steps_on_from_the_initial_posture(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    poses = probe.record(KEYS.hand_pose, codecs.decode_pose)
    body = procs.body(body_port, "realtime")
    brain = procs.brain(brain_port, body_port, "realtime")
    both = [body, brain]
    hand0, _ = _initial()
    wait_until(
        lambda: bool(poses) and poses[-1][1][0] > 1.2e9 and np.hypot(*(poses[-1][1][1][:2] - hand0)) > 0.03,
        30,
        "the hand moving away from its initial position",
        both,
    )
    reply = _ask(probe, keys.CONTROL_BODY_RESET)
    t_reply = time.monotonic()
    assert reply["time"] == 0.0 and np.hypot(*(np.array(reply["hand"][:2]) - hand0)) < 0.01, reply
    wait_until(
        lambda: any(at > t_reply and 0.1 < stamp * 1e-9 < 0.5 for at, (stamp, _) in list(poses)),
        10,
        "periods after the reset, with the time from 0",
        both,
    )
    assert body.alive() and brain.alive()


class _Publisher:
    def __init__(self) -> None:
        self.sent: list[bytes] = []

    def put(self, payload, **_kw) -> None:
        self.sent.append(bytes(payload))


def test_body_reset_is_the_next_observation_and_answers_from_before_it_do_not_step():
    """The handshake itself, without a session: what the body publishes and when it steps around a reset."""
    from standin_body import make_body

    from bridge.body_node import BodyNode, BodyNodeConfig, _Received
    from bridge.session import SessionConfig

    node = BodyNode(make_body(), BodyNodeConfig(), SessionConfig())
    poses = _Publisher()
    node.pub_info, node.pub_image, node.pub_joints, node.pub_clock = (_Publisher() for _ in range(4))
    node.pub_pose = poses

    def answer(stamp: int, part: str = "both") -> None:
        with node._cond:
            if part in ("both", "head"):
                node._head = _Received(stamp, np.zeros(2), time.monotonic())
            if part in ("both", "twist"):
                node._twist = _Received(stamp, np.array([0.2, 0.1, 0.0]), time.monotonic())
            node._advance_if_answered()

    node._obs = node.body.reset()
    node.publish(node._obs)
    node._period_start = time.perf_counter_ns()  # the lockstep loop is running
    for _ in range(10):
        answer(node.stamp_ns())
    assert node.steps == 10
    before = node.stamp_ns()  # observation 10 is out, the brain is answering it
    answer(before, "head")  # half of its answer is already here

    reply = node._ctl_reset({})
    stamp, pos = codecs.decode_pose(poses.sent[-1])
    assert stamp == 0 and reply["time"] == 0.0 and np.allclose(pos[:2], [0.5, 0.0], atol=1e-3)
    assert np.allclose(reply["hand"], pos) and node.stamp_ns() == 0

    answer(before, "twist")  # the rest of the answer to observation 10 arrives after the reset: no step
    answer(before)
    assert node.steps == 10 and len(poses.sent) == 12
    answer(0, "twist")  # only a whole answer to the reset observation steps the body
    assert node.steps == 10
    answer(0, "head")
    assert node.steps == 11 and codecs.decode_pose(poses.sent[-1])[0] == 10_000_000
