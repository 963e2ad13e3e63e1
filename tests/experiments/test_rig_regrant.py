"""A grant (``control/body/run``) is a put without a reply: if grants are lost on the way, BusRig sends its last one
again while no telemetry comes, and the loop goes on instead of stalling until the step timeout."""

from __future__ import annotations

import threading

import pytest

from body import BodyConfig
from experiments.rig import REGRANT_AFTER, BusRig


class _Dropping:
    """Stands in for the rig's grant publisher: drops every grant while ``dropping`` is set."""

    def __init__(self, publisher):
        self.publisher = publisher
        self.dropping = threading.Event()
        self.dropped = 0
        self.sent = 0

    def put(self, payload) -> None:
        if self.dropping.is_set():
            self.dropped += 1
            return
        self.sent += 1
        self.publisher.put(payload)


def test_grants_lost_for_a_while_are_sent_again_and_the_loop_goes_on():
    with BusRig(seed=0, step_timeout=4 * REGRANT_AFTER + 4.0) as rig:
        for _ in range(10):
            rig.step()
        pub = rig._run_pub = _Dropping(rig._run_pub)
        pub.dropping.set()
        # Long enough for the body to reach its last delivered limit and wait there (a period takes a few ms):
        # without a repeated grant nothing would ever move again.
        timer = threading.Timer(0.5 * REGRANT_AFTER, pub.dropping.clear)
        timer.start()
        try:
            t0 = rig.step().time
            for _ in range(30):
                tel = rig.step()
        finally:
            timer.cancel()
        assert pub.dropped >= 1  # grants were lost ...
        assert tel.time - t0 == pytest.approx(30 * BodyConfig().dt)  # ... and the body went on, period by period
