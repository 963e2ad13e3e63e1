"""FMU state (get/set, serialise; bytes that are no state), two instances in one process, and fmi2Reset."""

from __future__ import annotations

import dataclasses
import pathlib
import pickle

import numpy as np
import pytest
from fmpy.fmi1 import FMICallException

from fmu import state_bytes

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


class _Touch:
    """Unpickled by plain pickle, this would create a file: what a state's bytes must not be able to do."""

    def __init__(self, path: pathlib.Path):
        self.path = path

    def __reduce__(self):
        return (pathlib.Path.touch, (self.path,))


def _serialised(u: Unit2) -> bytes:
    state = u.slave.getFMUstate()
    data = bytes(u.slave.serializeFMUstate(state))
    u.slave.freeFMUstate(state)
    return data


def _assert_same(a, b, where: str = "state") -> None:
    """Equal values all the way down (arrays element by element; the bytes of two equal states can differ in how
    pickle shares objects)."""
    assert type(a) is type(b), where
    if isinstance(a, dict):
        assert a.keys() == b.keys(), where
        for k in a:
            _assert_same(a[k], b[k], f"{where}[{k!r}]")
    elif isinstance(a, list | tuple):
        assert len(a) == len(b), where
        for i, (x, y) in enumerate(zip(a, b, strict=True)):
            _assert_same(x, y, f"{where}[{i}]")
    elif isinstance(a, np.ndarray):
        np.testing.assert_array_equal(a, b, err_msg=where)
    elif dataclasses.is_dataclass(a):
        for f in dataclasses.fields(a):
            _assert_same(getattr(a, f.name), getattr(b, f.name), f"{where}.{f.name}")
    else:
        assert a == b, where


def _state(u: Unit2):
    state = state_bytes.from_bytes(_serialised(u))
    assert isinstance(state, dict), state
    return state


def test_bytes_that_are_no_state_are_refused_with_an_error_and_change_nothing(fmu2, tmp_path, capsys):
    """Truncated, foreign, of another version, naming a callable, a module of the project or numpy's own array
    pickle (whose dtype state can point an array anywhere): fmi2DeSerializeFMUstate returns fmi2Error (not
    pythonfmu's fmi2Fatal, after which the instance crashed the host), nothing they name is imported or called, and
    the unit's state is what it was. A state that deserialises but fails half way through fmi2SetFMUstate (one of
    step 20 with its variables cut short) is refused, and the unit is put back to where it was (step 35)."""
    with Unit2(fmu2) as u:
        _run(u, 0, 20)
        early = _state(u)
        _run(u, 20, 35)
        data = _serialised(u)
        reference = _run(u, 35, 50)
        good = u.slave.deSerializeFMUstate(data)
        u.slave.setFMUstate(good)  # back at step 35
        before = _state(u)
        header, body = data.split(b"\n", 1)
        marker = tmp_path / "ran"
        capsys.readouterr()
        unreadable = {
            "truncated": data[: len(data) // 2],
            "no header": body,
            "garbage": b"\x00" * 64,
            "another version": header.rsplit(b" ", 1)[0] + b" 0.0.1\n" + body,
            "names a callable": header + b"\n" + pickle.dumps(_Touch(marker)),
            "names a module of the project": header + b"\nclookreach.__main__\nmain\n.",  # would run the CLI
            "numpy's own pickle": header + b"\n" + pickle.dumps(np.zeros(3)),
        }
        for name, bad in unreadable.items():
            with pytest.raises(FMICallException, match="status 3"):
                u.slave.deSerializeFMUstate(bad)
            _assert_same(_state(u), before, name)
        assert not marker.exists() and "usage" not in capsys.readouterr().out
        early["reals"] = early["reals"][:3]  # the brain restores, then the variables do not
        tampered = u.slave.deSerializeFMUstate(state_bytes.to_bytes(early))
        with pytest.raises(FMICallException, match="status 3"):
            u.slave.setFMUstate(tampered)
        u.slave.freeFMUstate(tampered)
        _assert_same(_state(u), before)
        # like any rejected call that no value corrects, the refused set fails the next step once (fmu/README.md)
        u.set_inputs(35)
        with pytest.raises(FMICallException, match="status 3"):
            u.step(35 * DT, DT)
        # still a working unit: from the good state it steps on exactly as it did before any of this
        u.slave.setFMUstate(good)
        u.slave.freeFMUstate(good)
        np.testing.assert_array_equal(_run(u, 35, 50), reference)


def test_states_of_every_mode_read_back_as_they_were():
    """The restricted reading takes every state a brain has (look, learn, reach with obstacles and maps, idle),
    values and types as written."""
    from benchmarks.brain import _observation
    from brain.controller import Brain, BrainConfig

    obs = _observation()
    for mode in ("look", "learn", "reach", "idle"):
        brain = Brain(BrainConfig(seed=1))
        brain.set_mode(mode)
        brain.set_obstacles([[0.6, 0.0, 0.03]])
        for _ in range(40):
            brain.step(obs)
        state = {"brain": brain.snapshot(), "config": brain.config, "reals": np.arange(3.0), "x": np.float64(2)}
        back = state_bytes.from_bytes(state_bytes.to_bytes(state))
        assert not isinstance(back, state_bytes.Unreadable), back
        _assert_same(back, state, mode)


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
