"""A learning act that does not end is reported (``Brain.stalled``, the counter ``org.act_steps``) until it ends."""

from __future__ import annotations

import math

import pytest

from brain.controller import make_brain
from experiments.rig import InProcessRig


def test_a_learning_act_past_its_time_is_reported_until_the_act_ends():
    """With ``act_stall_s`` = 1 s, shorter than an act (~3-4 s), the first act is reported as stalled after 1 s of
    robot time and no sooner; when its CoS comes the report clears and the next act's time starts from zero."""
    brain = make_brain(seed=3, mode="learn", goals=[[0.6, 0.0], [0.6, 0.1]], act_stall_s=1.0)
    rig = InProcessRig(brain)
    dt = brain.config.dt
    first_report = None
    steps_at_end = None
    words = set()
    for k in range(1, 2001):
        tel = rig.step()
        if tel.counters["org.learning_acts"] == 1:
            steps_at_end = k
            break
        assert tel.counters["org.act_steps"] == k
        if brain.stalled:
            words.add(brain.stalled)
            if first_report is None:
                first_report = (k, brain.stalled)
                brain.set_mode("learn")  # the mode re-sent: the act goes on, and so does its time
    assert steps_at_end is not None, "the first act did not end within 20 s of robot time"
    k, message = first_report
    assert k == math.floor(1.0 / dt) + 1  # the first step past 1 s
    assert message.startswith("learning act 1 (goal (0.60, 0.00) m) not done after 1 s of robot time"), message
    assert words == {message}  # the same words for the whole stall
    assert brain.stalled is None and tel.counters["org.act_steps"] == 0
    for _ in range(50):
        tel = rig.step()
    assert brain.stalled is None and tel.counters["org.act_steps"] == 50


def test_only_the_learn_task_stalls():
    brain = make_brain(seed=0, mode="reach", act_stall_s=0.05)
    rig = InProcessRig(brain)
    for _ in range(20):
        tel = rig.step()
    assert brain.stalled is None and tel.counters["org.act_steps"] == 0


@pytest.mark.parametrize("bad", [0.0, -1.0, math.nan, math.inf, True, "30"])
def test_a_stall_time_that_is_not_a_positive_time_is_refused(bad):
    with pytest.raises(ValueError, match="act_stall_s"):
        make_brain(act_stall_s=bad)
