"""The brain's motor latency (BrainConfig.latency): with 1 period, the answer to observation k is the command the
fields produced from observation k-1, the fields themselves evolve exactly as without latency, and the answer is
known (``next_command``) before the observation is seen."""

from __future__ import annotations

import numpy as np
import pytest

from body import Body, BodyConfig, Scene, SceneObject
from brain.controller import Brain, BrainConfig

BALL = SceneObject("ball", (230, 40, 40), "sphere", 0.05, (0.6, 0.15), stand=0.129)
STEPS = 60


def _observations() -> list:
    """Observations of a body that saccades to a red ball under a latency-free brain (nonzero head commands)."""
    brain = Brain(BrainConfig(seed=1, latency=0))
    brain.set_mode("look", cue_hue=0.0)
    body = Body(BodyConfig(), scene=Scene())
    body.scene.add(BALL)
    obs = body.reset()
    out = []
    for _ in range(STEPS):
        out.append(obs)
        command, _ = brain.step(obs)
        obs = body.step(command)
    return out


@pytest.fixture(scope="module")
def observations():
    return _observations()


def _run(latency: int, observations) -> tuple[list, list, list]:
    brain = Brain(BrainConfig(seed=1, latency=latency))
    brain.set_mode("look", cue_hue=0.0)
    commands, early, nodes = [], [], []
    for obs in observations:
        early.append(brain.next_command)
        command, tel = brain.step(obs)
        commands.append(np.concatenate([command.head_velocity, command.hand_velocity]))
        nodes.append([v for _, v in sorted(tel.nodes.items())])
    return commands, early, nodes


def test_latency_one_answers_with_the_command_of_the_observation_before(observations):
    now, early0, nodes0 = _run(0, observations)
    late, early1, nodes1 = _run(1, observations)
    now, late = np.array(now), np.array(late)
    assert np.abs(now[:, :2]).max() > 0.05, "the ball should have drawn a saccade (else this test shows nothing)"
    assert not late[0].any(), "before any observation the brain has nothing to send"
    np.testing.assert_array_equal(late[1:], now[:-1])
    # The fields are the same with and without latency: only when the command leaves differs.
    np.testing.assert_array_equal(np.array(nodes1), np.array(nodes0))
    # The answer was known before its observation: what step() returned is what next_command said.
    assert all(e is None for e in early0)
    np.testing.assert_array_equal(late, [np.concatenate([e.head_velocity, e.hand_velocity]) for e in early1])


def test_the_queued_command_is_cleared_by_reset_and_carried_by_snapshots(observations):
    brain = Brain(BrainConfig(seed=1))
    brain.set_mode("look", cue_hue=0.0)
    k = 0
    while np.abs(brain.next_command.head_velocity).max() < 0.05:  # into the saccade
        brain.step(observations[k])
        k += 1
        assert k < STEPS - 1, "no saccade in the recorded observations"
    state = brain.snapshot()
    queued = brain.next_command
    brain.step(observations[k])
    assert not np.array_equal(brain.next_command.head_velocity, queued.head_velocity)
    brain.restore(state)
    np.testing.assert_array_equal(brain.next_command.head_velocity, queued.head_velocity)
    brain.reset()
    assert not brain.next_command.head_velocity.any() and not brain.next_command.hand_velocity.any()


@pytest.mark.parametrize("bad", [2, -1, 0.5, None])
def test_latency_other_than_zero_or_one_period_is_refused(bad):
    with pytest.raises(ValueError, match="latency must be 0 or 1"):
        Brain(BrainConfig(latency=bad))
