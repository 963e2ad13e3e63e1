"""The FMI 3.0 unit in fmpy, in this process: array inputs, state rollback, and fmi3Error after a bad input."""

from __future__ import annotations

import math
import shutil

import numpy as np
import pytest
from fmpy import extract, read_model_description
from fmpy.fmi1 import FMICallException
from fmpy.fmi3 import FMU3Slave

from fmu.hosts import inputs_at

DT = 0.01
ARRAYS = ("head_q", "arm_q", "hand_pos", "retina")


@pytest.fixture
def unit3(fmu3):
    md = read_model_description(str(fmu3))
    vr = {v.name: v.valueReference for v in md.modelVariables}
    shape = tuple(int(d.start) for d in next(v for v in md.modelVariables if v.name == "retina").dimensions)
    tmp = extract(str(fmu3))
    slave = FMU3Slave(
        guid=md.instantiationToken, unzipDirectory=tmp, modelIdentifier="LookReachBrain", instanceName="u3"
    )
    slave.instantiate(loggingOn=True)
    slave.enterInitializationMode(startTime=0.0)
    slave.exitInitializationMode()
    yield slave, vr, shape
    slave.terminate()
    slave.freeInstance()
    shutil.rmtree(tmp, ignore_errors=True)


def _run(slave, vr, shape, k0, k1):
    rows = []
    for k in range(k0, k1):
        inputs = inputs_at(k, 100, shape)
        slave.setFloat64([vr[a] for a in ARRAYS], np.concatenate([inputs[a] for a in ARRAYS]).tolist())
        slave.setInt32([vr["mode"]], [inputs["mode"]])
        slave.doStep(currentCommunicationPoint=k * DT, communicationStepSize=DT)
        rows.append(slave.getFloat64([vr["head_velocity"], vr["nodes.look.ebn"], vr["time"]], nValues=4))
    return np.array(rows)


def test_fmi3_rollback_reproduces_the_outputs(unit3):
    slave, vr, shape = unit3
    _run(slave, vr, shape, 0, 30)
    state = slave.getFMUState()
    first = _run(slave, vr, shape, 30, 70)
    slave.setFMUState(state)
    again = _run(slave, vr, shape, 30, 70)
    slave.freeFMUState(state)
    assert np.abs(first[:, 0]).max() > 0.1
    np.testing.assert_allclose(first[:, 3], (np.arange(30, 70) + 1) * DT)  # the independent variable
    np.testing.assert_array_equal(again, first)


def test_fmi3_nan_input_makes_the_next_step_an_error(unit3):
    slave, vr, shape = unit3
    _run(slave, vr, shape, 0, 5)
    slave.setFloat64([vr["head_q"]], [math.nan, 0.9])
    with pytest.raises(FMICallException, match="status 3"):
        slave.doStep(currentCommunicationPoint=5 * DT, communicationStepSize=DT)
    rows = _run(slave, vr, shape, 5, 10)  # the unit goes on with the last good values
    assert np.all(np.isfinite(rows))
    assert slave.getInt32([vr["steps"]])[0] == 10


def test_fmi3_bytes_that_are_no_state_are_refused_and_change_nothing(unit3):
    """pythonfmu3 turns an exception in deserialise into fmi3Fatal: the unit gives a state it refuses when set
    instead (logged with status Error; the next step fails once, as after any refused call), and keeps its own."""
    slave, vr, shape = unit3
    _run(slave, vr, shape, 0, 30)
    state = slave.getFMUState()
    data = slave.serializeFMUState(state)
    reference = _run(slave, vr, shape, 30, 50)
    slave.setFMUState(state)
    for bad in (data[: len(data) // 2], b"\x00" * 64):
        foreign = slave.deserializeFMUState(bad)
        slave.setFMUState(foreign)
        slave.freeFMUState(foreign)
        with pytest.raises(FMICallException, match="status 3"):
            slave.doStep(currentCommunicationPoint=30 * DT, communicationStepSize=DT)
        assert slave.getInt32([vr["steps"]])[0] == 30  # still at its own state
    slave.setFMUState(state)
    slave.freeFMUState(state)
    np.testing.assert_array_equal(_run(slave, vr, shape, 30, 50), reference)


def test_a_state_refused_by_one_unit_is_not_reported_by_another(unit3, fmu2):
    """The FMI 3 unit keeps the reason a deserialise failed (for the FMI 2 unit's front library, which asks right
    after the call): the next call into any unit clears it, so an FMI 2 unit built next does not report it."""
    from .inproc import Unit2

    slave, _, _ = unit3
    slave.deserializeFMUState(b"\x00" * 64)  # fmi3OK: refused only when set
    with Unit2(fmu2) as u:  # instantiate, set up, initialise: each checked by the front library
        u.set_inputs(0)
        u.step(0.0, DT)
        assert u.get("steps") == 1
