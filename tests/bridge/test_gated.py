"""Gated lockstep (``BodyNodeConfig.gated``, ``control/body/run``): the body advances only as far as it is allowed,
holds there without re-publishing, and refuses malformed limits: the handshake without a session, then limits sent
as puts to a body process."""

from __future__ import annotations

import json
import threading
import time

import numpy as np
import pytest
from conftest import free_port, wait_until

from bridge import keys
from bridge.body_node import BodyNode, BodyNodeConfig, _Received
from bridge.control import ControlError, request
from bridge.session import SessionConfig


class _Publisher:
    def __init__(self) -> None:
        self.sent = 0

    def put(self, payload, **_kw) -> None:
        self.sent += 1


def _node(**config) -> tuple[BodyNode, _Publisher]:
    from standin_body import make_body

    node = BodyNode(make_body(), BodyNodeConfig(**config), SessionConfig())
    joints = _Publisher()
    node.pub_info, node.pub_image, node.pub_pose, node.pub_clock = (_Publisher() for _ in range(4))
    node.pub_joints = joints
    return node, joints


def _start(node: BodyNode) -> None:
    node._obs = node.body.reset()
    node.publish(node._obs)
    node._period_start = time.perf_counter_ns()  # the lockstep loop is running


def _answer(node: BodyNode) -> None:
    """The brain's whole answer to the observation the body published last."""
    stamp = node.stamp_ns()
    with node._cond:
        node._head = _Received(stamp, np.zeros(2), time.monotonic())
        node._twist = _Received(stamp, np.array([0.1, 0.0, 0.0]), time.monotonic())
        node._advance_if_answered()


def test_a_gated_body_advances_exactly_to_its_limit_and_the_held_answer_counts():
    node, joints = _node(gated=True)
    _start(node)
    _answer(node)
    assert node.steps == 0, "a gated body starts held: observation 0 is answered, no period runs"
    reply = node._ctl_run({"until": 3})
    assert reply["until"] == 3 and reply["steps"] == 1, "the answer held at the limit steps the body at once"
    for _ in range(5):
        _answer(node)
    assert node.steps == 3 and joints.sent == 4, "three periods, four observations (0..3), nothing beyond the limit"
    assert node._ctl_run({"until": 2})["steps"] == 3, "a limit below the count holds the body where it is"
    _answer(node)
    assert node.steps == 3
    node._ctl_run({"until": None})
    for _ in range(4):
        _answer(node)
    assert node.steps == 8, "no limit: every answer steps the body, as ungated"


def test_a_held_body_does_not_republish_but_an_unanswered_one_does():
    node, joints = _node(gated=True, resend_period=0.02)
    loop = threading.Thread(target=node._lockstep_loop, args=(time.monotonic(),), daemon=True)
    loop.start()
    try:
        deadline = time.monotonic() + 5.0
        while joints.sent < 3 and time.monotonic() < deadline:  # observation 0, then re-sent: nobody answers
            time.sleep(0.01)
        assert joints.sent >= 3, "an unanswered observation is re-published every resend period"
        _answer(node)  # answered, and held at the limit 0
        held_from = joints.sent
        time.sleep(0.2)  # ten resend periods
        assert joints.sent == held_from, "a held body with its answer re-publishes nothing"
        node._ctl_run({"until": 1})
        assert node.steps == 1 and joints.sent == held_from + 1
    finally:
        node.stopping.set()
        node._wake()
        loop.join(timeout=5.0)
    assert not loop.is_alive()


@pytest.mark.parametrize(
    "request_, message",
    [
        ({"until": -1}, "'until' must be a period count in 0..9007199254740992 or null, got -1"),
        ({"until": 2.5}, "'until' must be a period count in 0..9007199254740992 or null, got 2.5"),
        ({"until": True}, "'until' must be a period count in 0..9007199254740992 or null, got True"),
        ({"until": "10"}, "'until' must be a period count in 0..9007199254740992 or null, got '10'"),
        ({"until": 2**70}, "'until' must be a period count in 0..9007199254740992 or null, got 1180591620717411303424"),
        ({"until": 10**400}, "'until' must be a period count in 0..9007199254740992 or null, got 10000000000"),
        ({}, "takes one field 'until', got []"),
        ({"until": 3, "steps": 3}, "takes one field 'until', got ['steps', 'until']"),
    ],
)
def test_malformed_limits_are_refused_and_change_nothing(request_, message):
    node, _ = _node(gated=True)
    _start(node)
    node._ctl_run({"until": 2})
    with pytest.raises(ControlError) as err:
        node._ctl_run(request_)
    assert message in str(err.value)
    assert node._until == 2


def test_a_free_running_body_refuses_limits_and_cannot_be_built_gated():
    node, _ = _node(mode="realtime")
    with pytest.raises(ControlError, match=f"{keys.CONTROL_BODY_RUN} needs a lockstep body"):
        node._ctl_run({"until": 5})
    with pytest.raises(ValueError, match="gated body runs in lockstep only"):
        BodyNodeConfig(mode="realtime", gated=True)


def test_limits_sent_as_puts_move_a_gated_body_process_and_bad_ones_are_counted(procs, probe_factory):
    """``control/body/run`` also as a put (what BusRig sends): no reply, the same effect, the same refusals."""
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    body = procs.body(body_port, "lockstep", "--gated")
    brain = procs.brain(brain_port, body_port, "lockstep", controller="idle")
    ns = keys.Keys("caren")

    def status() -> dict:
        try:
            return request(probe.session, ns.sub(keys.CONTROL_BODY_STATUS), None, timeout=2.0)
        except ControlError:  # not up yet
            return {}

    wait_until(lambda: status().get("until") == 0, 30, "a held body", [body, brain])
    run = ns.sub(keys.CONTROL_BODY_RUN)
    probe.session.put(run, json.dumps({"until": 7}))
    wait_until(lambda: status().get("steps") == 7, 30, "seven periods", [body, brain])
    for bad in (b"not json", json.dumps({"until": -1}), json.dumps({"until": 9, "more": 1}), json.dumps([1])):
        probe.session.put(run, bad)
    wait_until(
        lambda: status().get("rejected", {}).get(f"{keys.CONTROL_BODY_RUN}:bad_request") == 4,
        10,
        "four refusals counted",
        [body, brain],
    )
    assert status()["steps"] == 7 and status()["until"] == 7, "refused limits change nothing"
    probe.session.put(run, json.dumps({"until": 9}))
    wait_until(lambda: status().get("steps") == 9, 30, "two more periods", [body, brain])
    assert body.alive() and brain.alive()
