"""Bad input in a host process (fmpy, FMI 2.0): every bad call is logged with status Error and makes the next step
fail (fmi2Discard, the only non-fatal failure pythonfmu 0.7 can return; see fmu.brain_unit), nothing bad is stored,
and the host process and the instance go on."""

from __future__ import annotations

import math

import pytest

from .conftest import finish_host, start_host

DISCARD = "fmi2DoStep failed with status 2 (discard)"


@pytest.fixture(scope="module")
def faults(fmu2, tmp_path_factory):
    out = tmp_path_factory.mktemp("faults") / "record.json"
    record, stdout = finish_host(start_host("faults", fmu2, out), out)
    return dict(record["calls"]), record, stdout.splitlines()


@pytest.mark.parametrize("call, message", [
    ("set dt=-1", "dt = -1.0 rejected: must be within [0.0001, inf]"),
    ("set dt=nan", "dt = nan rejected: not a finite number"),
    ("exit init with missing maps", "maps_path: /nonexistent/maps.npz: no such maps file"),
    ("set head_q[1]=nan", "head_q[1] = nan rejected: not a finite number"),
    ("set retina[1,1,1]=inf", "retina[1,1,1] = inf rejected: not a finite number"),
    ("set mode=99", "mode = 99 rejected: allowed 0..1"),
    ("set output head_velocity[1]", "head_velocity is an output variable and cannot be set"),
    ("set fixed parameter dt after init", "dt is a fixed parameter"),
])
def test_bad_call_is_logged_as_an_error(faults, call, message):
    calls, _, lines = faults
    assert call in calls
    # fmpy's logger prints the unit's messages as "[ERROR] ..."
    assert any(line.startswith("[ERROR]") and message in line for line in lines), "\n".join(lines[-40:])


@pytest.mark.parametrize("call", ["set head_q[1]=nan", "set retina[1,1,1]=inf", "set mode=99",
                                  "set output head_velocity[1]", "set fixed parameter dt after init"])
def test_the_step_after_a_bad_call_fails_and_the_next_one_runs(faults, call):
    calls, _, lines = faults
    assert DISCARD in calls[f"step after {call}"]
    assert any(line.startswith("[ERROR] step from t =") and "earlier call was rejected" in line for line in lines)


def test_a_unit_whose_initialisation_failed_refuses_every_step(faults):
    calls, _, lines = faults
    assert DISCARD in calls["step after failed init"] and DISCARD in calls["step again after failed init"]
    assert any("the unit is not initialised: maps_path: /nonexistent/maps.npz" in line for line in lines)


def test_the_instance_keeps_running_with_its_good_values(faults):
    calls, record, _ = faults
    steps = [v for k, v in calls.items() if k.startswith("doStep")]
    assert len(steps) == 30 and all(v == "ok" for v in steps)
    assert record["steps"] == 30 and record["outputs_finite"]
    # rejected values were not stored
    assert record["dt"] == 0.01 and record["mode"] == 1
    assert record["head_q1"] == pytest.approx(0.05 * math.sin(0.1 * 29))  # the schedule of fmu.hosts.inputs_at
