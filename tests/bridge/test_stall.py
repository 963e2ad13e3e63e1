"""A stalled learning act, as the bus reports it: the brain's diagnostics go to WARN with the act in words, and back
to OK when the act ends (real body and DNF brain processes over a real Zenoh session on 127.0.0.1)."""

from __future__ import annotations

import pytest
import rostypes
from conftest import free_port, real_body_available, wait_until

from bridge.keys import Keys

KEYS = Keys("caren")


def _brain_status(diags):
    for _, arr in reversed(diags):
        if isinstance(arr, Exception):
            raise AssertionError(f"undecodable diagnostics: {arr}")
        for status in arr.status:
            if status.name == "lookreach/brain":
                return int(status.level), status.message, {kv.key: kv.value for kv in status.values}
    return None


@pytest.mark.skipif(not real_body_available(), reason="needs the real body (a hand the camera sees)")
def test_a_learning_act_past_its_time_warns_in_diagnostics_until_it_ends(procs, probe_factory):
    body_port, brain_port = free_port(), free_port()
    probe = probe_factory(body_port, brain_port)
    diags = probe.record(KEYS.diagnostics, rostypes.decode("diagnostic_msgs/msg/DiagnosticArray"))
    # Real time, so that the WARN (from 1 s into the act to its end, ~3 s) and the OK after it span several of the
    # diagnostics' 0.5 s periods whatever the machine's speed; 1 s is shorter than an act (~3-4 s): the act is
    # reported stalled, then ends. One goal: no act follows, so the warning stays cleared.
    body = procs.body(body_port, "realtime")
    options = ["--option", 'mode="learn"', "--option", "goals=[[0.6, 0.0]]", "--option", "act_stall_s=1.0"]
    brain = procs.brain(brain_port, body_port, "realtime", *options, controller="dnf", seed=3)
    running = [body, brain]
    seen = []  # the status the wait saw (a newer one could already be past the act)

    def warning() -> bool:
        status = _brain_status(diags)
        if status and status[0] == 1:
            seen.append(status)
        return bool(seen)

    wait_until(warning, 60, "a WARN for the stalled act", running)
    level, message, values = seen[0]
    assert values["stalled"] == message and values["rejected_total"] == "0"
    assert message == "learning act 1 (goal (0.60, 0.00) m) not done after 1 s of robot time (acts take ~3-4 s)"
    warned = lambda: sum(1 for _, a in diags for st in a.status if st.name == "lookreach/brain" and st.level == 1)  # noqa: E731
    n = warned()
    wait_until(lambda: warned() >= n + 2, 10, "two more WARN periods", running)
    assert brain.log().count("controller stalled: learning act 1") == 1  # logged once, not every period
    # The act ends (its CoS): OK again, and the stall is gone from the values.
    wait_until(lambda: _brain_status(diags)[0] == 0, 60, "the act to end and the warning to clear", running)
    level, message, values = _brain_status(diags)
    assert message == "ok" and values["stalled"] == ""
    assert "controller no longer stalled" in brain.log()
    assert body.alive() and brain.alive()
