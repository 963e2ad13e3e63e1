"""A controller with latency (``next_command``) is answered for before it steps, so that the body can move while
the brain integrates; a failed step makes the next answer zero. The node's step itself, without a session."""

from __future__ import annotations

from types import SimpleNamespace

import numpy as np

from bridge import codecs
from bridge.brain_node import BrainNode, BrainNodeConfig
from bridge.session import SessionConfig
from lookreach.interfaces import CameraIntrinsics, Command, Telemetry

INTR = CameraIntrinsics(8, 6, 10.0, 10.0, 4.0, 3.0)


class _Publisher:
    matching_status = SimpleNamespace(matching=False)

    def __init__(self) -> None:
        self.sent: list[bytes] = []

    def put(self, payload, **_kw) -> None:
        self.sent.append(bytes(payload))


class _Latent:
    """Answers observation k with a command made from observation k-1 (its hand x as the hand's x velocity)."""

    def __init__(self, twists: _Publisher) -> None:
        self.twists = twists
        self.queued = Command.zero()
        self.sent_before_step: list[int] = []
        self.fail = False

    @property
    def next_command(self) -> Command:
        return self.queued

    def reset(self) -> None:
        self.queued = Command.zero()

    def step(self, obs):
        self.sent_before_step.append(len(self.twists.sent))
        if self.fail:
            raise RuntimeError("a bug in the controller")
        answer, self.queued = self.queued, Command(np.zeros(2), np.array([obs.hand_pos[0], 0.0, 0.0]))
        return answer, Telemetry(time=obs.time)


def _node():
    twists = _Publisher()
    ctl = _Latent(twists)
    node = BrainNode(ctl, BrainNodeConfig(), SessionConfig())
    node.pub_head, node.pub_twist, node.pub_telemetry = _Publisher(), twists, _Publisher()
    return node, ctl, twists


def _observe(node, k: int, x: float) -> None:
    reading = codecs.JointReading(k * 10_000_000, np.zeros(2), np.zeros(7))
    node._step(reading, np.array([x, 0.0, 0.3]), np.zeros((INTR.height, INTR.width, 3), np.uint8), INTR)


def test_the_answer_leaves_before_the_step_and_is_the_command_of_the_observation_before():
    node, ctl, twists = _node()
    for k, x in enumerate((0.4, 0.5, 0.6)):
        _observe(node, k, x)
    assert ctl.sent_before_step == [1, 2, 3], "each answer must be out before the controller steps"
    answers = [codecs.decode_twist(raw) for raw in twists.sent]
    assert [stamp for stamp, _ in answers] == [0, 10_000_000, 20_000_000]  # each stamped with its observation
    assert [v[0] for _, v in answers] == [0.0, 0.4, 0.5]  # made from the observation before
    assert node.steps == 3 and node.stamp_ns() == 20_000_000


def test_while_the_controller_fails_the_answer_is_zero_not_its_queued_command():
    node, ctl, twists = _node()
    _observe(node, 0, 0.4)
    _observe(node, 1, 0.5)  # answers 0.4, queues 0.5
    ctl.fail = True
    _observe(node, 2, 0.6)  # answers 0.5 (out before the step), then the step fails
    _observe(node, 3, 0.7)  # the controller failed last time: zero, not the 0.5 it still holds; fails again
    values = [codecs.decode_twist(raw)[1][0] for raw in twists.sent]
    assert values == [0.0, 0.4, 0.5, 0.0], values
    assert node.controller_errors == 2
    ctl.fail = False
    _observe(node, 4, 0.8)  # a step that works: its own answer (the 0.5 it still held), sent after it
    _observe(node, 5, 0.9)  # and from then on the early answers again
    assert ctl.sent_before_step[-2:] == [4, 6]
    assert [codecs.decode_twist(raw)[1][0] for raw in twists.sent[-2:]] == [0.5, 0.8]
