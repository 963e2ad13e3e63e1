"""``control/brain/obstacles``: the experiment declares obstacles to the brain's arm; bad requests change nothing."""

from __future__ import annotations

import pytest
from conftest import free_port, wait_until

from bridge import keys
from bridge.brain_node import MAX_OBSTACLES
from bridge.control import ControlError, request

KEYS = keys.Keys("caren")


def _ask(probe, payload: dict | None = None, suffix: str = keys.CONTROL_BRAIN_OBSTACLES) -> dict:
    return request(probe.session, KEYS.sub(suffix), payload, timeout=10.0)


def _up(probe) -> bool:
    try:
        return _ask(probe, suffix=keys.CONTROL_BRAIN_STATUS)["ok"]
    except ControlError:
        return False


def test_obstacles_are_declared_read_back_and_bad_requests_are_refused_and_counted(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(brain_port)
    brain = procs.brain(brain_port, body_port, "lockstep", controller="dnf")  # the real brain, no body needed
    wait_until(lambda: _up(probe), 60, "the brain", [brain])

    assert _ask(probe) == {"ok": True, "obstacles": []}
    good = [[0.575, -0.125, 0.03], [0.7, 0.1, 0.05]]
    assert _ask(probe, {"obstacles": good}) == {"ok": True, "obstacles": good}
    assert _ask(probe)["obstacles"] == good

    bad = [
        ({"obstacles": "post"}, "must be a list"),
        ({"obstacles": [[0.6, 0.1]]}, r"obstacles\[0\]' must be \[x, y, r\]"),
        ({"obstacles": [[0.6, "left", 0.03]]}, r"obstacles\[0\]': y must be a finite number"),
        ({"obstacles": [good[0], [float("nan"), 0.0, 0.03]]}, r"obstacles\[1\]': x must be a finite number"),
        ({"obstacles": [[0.6, 0.1, 0.0]]}, "radius r must be in"),
        ({"obstacles": [[0.6, 0.1, -0.03]]}, "radius r must be in"),
        ({"obstacles": [[0.6, 0.1, 0.03]] * (MAX_OBSTACLES + 1)}, f"at most {MAX_OBSTACLES}"),
        ({"obstacles": [[10**400, 0.1, 0.03]]}, r"obstacles\[0\]': x must be a finite number"),  # beyond a float
    ]
    for payload, message in bad:
        with pytest.raises(ControlError, match=message):
            _ask(probe, payload)
    assert _ask(probe)["obstacles"] == good, "a refused request must leave the obstacles as they were"
    rejected = _ask(probe, suffix=keys.CONTROL_BRAIN_STATUS)["rejected"]
    assert rejected.get(f"{keys.CONTROL_BRAIN_OBSTACLES}:bad_request") == len(bad)

    assert _ask(probe, {"obstacles": []})["obstacles"] == []  # an empty list clears them
    assert _ask(probe)["obstacles"] == []
    assert brain.alive()
