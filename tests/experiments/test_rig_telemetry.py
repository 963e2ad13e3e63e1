"""Telemetry the bus rig cannot decode is skipped and counted, and a rig that then waits in vain says what it got."""

from __future__ import annotations

import queue
import time

import pytest

from experiments.rig import BusRig, RigError


def test_undecodable_telemetry_is_counted_and_the_loop_goes_on():
    with BusRig(seed=0) as rig:
        for _ in range(5):
            rig.step()
        for payload in (b"", b"\x00\x01\x00\x00garbage", b"{not cdr}"):
            rig.session.put(rig.keys.telemetry, payload)
        deadline = time.monotonic() + 10.0
        while rig.bad_telemetry < 3 and time.monotonic() < deadline:
            time.sleep(0.05)
        assert rig.bad_telemetry == 3
        t0 = rig.step().time
        assert rig.step().time > t0  # the brain's own telemetry still arrives


class _Sample:
    class payload:  # noqa: N801 - mimics zenoh.ZBytes
        @staticmethod
        def to_bytes() -> bytes:
            return b"\x00\x01\x00\x00garbage"


def test_a_rig_that_gets_only_undecodable_telemetry_names_it_when_it_gives_up():
    rig = object.__new__(BusRig)  # no processes: only the receiving side is exercised
    rig.procs, rig._granted, rig._skip_through, rig.step_timeout = {}, 0, -1, 0.2
    rig.bad_telemetry, rig._bad_telemetry_reason, rig._telemetry = 0, "", queue.Queue()
    rig._on_telemetry(_Sample())
    assert rig.bad_telemetry == 1 and rig._telemetry.empty()
    with pytest.raises(RigError, match=r"no telemetry for 0.2 s \(1 telemetry messages could not be decoded, the last"):
        rig._receive()
