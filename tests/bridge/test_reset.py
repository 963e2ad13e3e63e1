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
    wait_until(lambda: _up(probe, keys.CONTROL_BODY_STATUS) and _up(probe, keys.CONTROL_BRAIN_STATUS), 60,
               "both nodes", both)
    hand0, head0 = _initial()

    def moved() -> bool:
        return bool(poses) and np.hypot(*(poses[-1][1][1][:2] - hand0)) > 0.03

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
        return times[times.index(0.0):] if 0.0 in times else []

    wait_until(lambda: len(restarted()) > 30, 30, "telemetry after the reset", both)
    times = restarted()
    assert np.allclose(np.diff(times), 0.01, atol=1e-6), f"the brain skipped or repeated a period: {times[:40]}"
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
    wait_until(lambda: _ask(probe, keys.CONTROL_BRAIN_STATUS)["steps"] > out["steps"] + 10, 30,
               "brain steps after its reset", both)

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
