"""FMU state (get/set, serialise), two instances in one process, and fmi2Reset."""

from __future__ import annotations

import numpy as np

from .inproc import Unit2

DT = 0.01


def _run(u: Unit2, k0: int, k1: int, shift: int = 0) -> np.ndarray:
    rows = []
    for k in range(k0, k1):
        u.set_inputs(k, shift=shift)
        u.step(k * DT, DT)
        rows.append(u.outputs())
    return np.array(rows)


def test_rollback_reproduces_the_outputs(fmu2):
    with Unit2(fmu2) as u:
        _run(u, 0, 30)
        state = u.slave.getFMUstate()
        first = _run(u, 30, 70)  # through the saccade
        assert np.abs(first[:, u.out_names.index("head_velocity[1]")]).max() > 0.1
        u.slave.setFMUstate(state)
        assert u.get("steps") == 30
        again = _run(u, 30, 70)
        u.slave.setFMUstate(state)  # a state can be set more than once
        third = _run(u, 30, 70)
        u.slave.freeFMUstate(state)
    np.testing.assert_array_equal(again, first)
    np.testing.assert_array_equal(third, first)


def test_serialised_state_round_trip(fmu2):
    with Unit2(fmu2) as u:
        _run(u, 0, 35)
        state = u.slave.getFMUstate()
        data = u.slave.serializeFMUstate(state)
        u.slave.freeFMUstate(state)
        first = _run(u, 35, 60)
        restored = u.slave.deSerializeFMUstate(data)
        u.slave.setFMUstate(restored)
        again = _run(u, 35, 60)
        u.slave.freeFMUstate(restored)
    assert len(data) > 1000
    np.testing.assert_array_equal(again, first)


def test_two_instances_in_one_process_are_independent(fmu2):
    with Unit2(fmu2, name="alone") as a:
        alone = _run(a, 0, 60)
    with Unit2(fmu2, name="b") as b, Unit2(fmu2, name="c", seed=7) as c:
        rows_b, rows_c = [], []
        for k in range(60):
            # c sees another scene and steps with another seed, interleaved call by call with b
            c.set_inputs(k, shift=-20)
            b.set_inputs(k)
            c.step(k * DT, DT)
            b.step(k * DT, DT)
            rows_b.append(b.outputs())
            rows_c.append(c.outputs())
        assert c.get("seed") == 7 and b.get("seed") == 0
    np.testing.assert_array_equal(np.array(rows_b), alone)
    assert not np.allclose(np.array(rows_c), alone)


def test_reset_returns_to_the_instantiated_state(fmu2):
    with Unit2(fmu2, seed=3) as u:
        first = _run(u, 0, 50)
        assert u.get("seed") == 3
        u.slave.reset()
        # parameters are back at their start values, the brain at rest
        assert u.get("seed") == 0 and u.get("steps") == 0
        assert not np.any(u.outputs())
        u.initialize(seed=3)
        again = _run(u, 0, 50)
    np.testing.assert_array_equal(again, first)
