"""The FMI 2.0 unit in fmpy, libcosim and ecos, and the FMI 3.0 unit in fmpy, each in its own process, on the same
input schedule: the recorded outputs agree value by value, and every host loaded the brain shipped in the unit."""

from __future__ import annotations

import numpy as np
import pytest

from .conftest import ROOT, finish_host, start_host

STEPS = "100"


@pytest.fixture(scope="module")
def records(units, tmp_path_factory) -> dict[str, dict]:
    # All four hosts at once: each is a separate process, and two cores run them side by side.
    jobs = {}
    for host, fmi in (("fmpy", 2), ("libcosim", 2), ("ecos", 2), ("fmpy3", 3)):
        out = tmp_path_factory.mktemp(host) / "record.json"
        jobs[host] = (start_host(host, units[fmi], out, "--steps", STEPS), out)
    return {host: finish_host(proc, out)[0] for host, (proc, out) in jobs.items()}


def _table(record: dict, names: list[str]) -> np.ndarray:
    rows = np.array(record["rows"])
    return rows[:, [record["names"].index(n) for n in names]]


def test_the_reference_run_does_something(records):
    ref = records["fmpy"]
    rows = _table(ref, ["head_velocity[1]", "head_velocity[2]", "nodes.look.ebn", "steps"])
    assert rows.shape == (int(STEPS), 4)
    # a saccade: the burst node fires and the head is commanded at a real speed (> 0.1 rad/s) ...
    assert rows[:, 2].max() > 0.9 and np.abs(rows[:, :2]).max() > 0.1
    # ... and also rests (the command is not constant)
    assert np.abs(rows[:, :2]).min() < 1e-2
    np.testing.assert_array_equal(rows[:, 3], np.arange(1, int(STEPS) + 1))


@pytest.mark.parametrize("host", ["libcosim", "ecos", "fmpy3"])
def test_every_host_records_the_same_outputs(records, host):
    ref = records["fmpy"]
    other = records[host]
    assert other["names"] == ref["names"] if host != "fmpy3" else set(other["names"]) == set(ref["names"])
    a, b = _table(ref, ref["names"]), _table(other, ref["names"])
    assert a.shape == b.shape
    np.testing.assert_allclose(b, a, rtol=0, atol=1e-12)


@pytest.mark.parametrize("host", ["fmpy", "libcosim", "ecos", "fmpy3"])
def test_the_unit_runs_its_own_copy_of_the_brain(records, host):
    origin = records[host]["brain_from"]
    assert origin.endswith("resources/brain/__init__.py"), origin
    assert not origin.startswith(str(ROOT)), origin


@pytest.mark.parametrize("host", ["fmpy", "libcosim", "ecos", "fmpy3"])
def test_the_unit_defuses_pythonfmus_exit_fault_in_every_host(records, host):
    # The binary that holds pythonfmu's interpreter state (fmu/exit_guard.py): the FMI 2.0 unit's inner library
    # behind its front library, the FMI 3.0 unit's only one.
    guarded = records[host]["guarded"]
    expected = "_pythonfmu.so" if host != "fmpy3" else "/binaries/x86_64-linux/LookReachBrain.so"
    assert len(guarded) == 1 and guarded[0].endswith(expected), guarded
