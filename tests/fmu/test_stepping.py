"""do_step runs as many internal Euler steps as the host step covers: variable and sub-dt step sizes, remainders, a
non-zero start time, and a dt parameter that differs from the host step - checked against the in-process Brain."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brain.controller import Brain, BrainConfig
from fmu.variables import retina_of
from lookreach.interfaces import Observation

from .inproc import Unit2

DT = 0.01


@pytest.fixture(scope="module")
def uniform(fmu2) -> list[np.ndarray]:
    """Outputs after internal step n (index n - 1) with the inputs of point 0 held, 10 ms host steps."""
    with Unit2(fmu2) as u:
        u.set_inputs(0)
        rows = []
        for k in range(60):
            u.step(k * DT, DT)
            rows.append(u.outputs())
    return rows


def test_irregular_host_steps_give_the_outputs_of_the_steps_done(fmu2, uniform):
    sizes = [0.025, 0.005, 0.0133, 0.0017, 0.03, 0.0125, 0.004, 0.0185]
    with Unit2(fmu2) as u:
        u.set_inputs(0)
        t, seen = 0.0, 0
        for i in range(40):
            h = sizes[i % len(sizes)]
            u.step(t, h)
            t += h
            n = math.floor(t / DT + 1e-6)
            assert u.get("steps") == n, (i, t)
            if n:
                np.testing.assert_array_equal(u.outputs(), uniform[n - 1])
                seen += 1
            else:
                assert not np.any(u.outputs())
            if n >= len(uniform):
                break
    assert seen > 20


def test_host_steps_shorter_than_dt_carry_their_remainder(fmu2):
    with Unit2(fmu2) as u:
        u.set_inputs(0)
        counts = []
        for k in range(25):
            u.step(k * 0.004, 0.004)
            counts.append(u.get("steps"))
    assert counts == [math.floor((k + 1) * 0.004 / DT + 1e-6) for k in range(25)]
    assert counts[:5] == [0, 0, 1, 1, 2]


def test_steps_count_from_the_start_time(fmu2, uniform):
    with Unit2(fmu2, start_time=5.0) as u:
        u.set_inputs(0)
        for k in range(10):
            u.step(5.0 + k * DT, DT)
        assert u.get("steps") == 10
        np.testing.assert_array_equal(u.outputs(), uniform[9])


def test_internal_dt_is_a_parameter_and_matches_the_brain_stepped_as_often(fmu2):
    """dt = 5 ms under 10 ms host steps: two Euler steps per host step, as Brain(dt=0.005) stepped twice on the same
    observation."""
    cfg = BrainConfig(dt=0.005, seed=0)
    brain = Brain(cfg)
    brain.set_mode("look")
    retina = retina_of(cfg)
    with Unit2(fmu2, dt=0.005) as u:
        ours, theirs = [], []
        for k in range(70):
            inputs = u.set_inputs(k)
            u.step(k * DT, DT)
            ours.append([u.output("head_velocity[1]"), u.output("head_velocity[2]"), u.output("nodes.look.ebn")])
            image = np.rint(inputs["retina"] * 255).astype(np.uint8).reshape(retina.shape)
            for j in range(2):
                obs = Observation(
                    time=k * DT + j * 0.005,
                    image=image,
                    intrinsics=retina.intrinsics(math.pi / 3),
                    head_q=inputs["head_q"],
                    arm_q=inputs["arm_q"],
                    hand_pos=inputs["hand_pos"],
                )
                cmd, tel = brain.step(obs)
            theirs.append([*cmd.head_velocity, tel.nodes["look.ebn"]])
        assert u.get("steps") == 140
    ours, theirs = np.array(ours), np.array(theirs)
    assert np.abs(theirs[:, :2]).max() > 0.1  # the comparison covers a saccade
    np.testing.assert_allclose(ours, theirs, rtol=0, atol=1e-12)


def test_latency_parameter_delays_the_commands_by_one_internal_step_and_not_the_fields(fmu2):
    runs = {}
    for latency in (0, 1):
        with Unit2(fmu2, latency=latency) as u:
            rows = []
            for k in range(60):
                u.set_inputs(k)
                u.step(k * DT, DT)
                rows.append([u.output("head_velocity[1]"), u.output("head_velocity[2]"), u.output("nodes.look.ebn")])
            runs[latency] = np.array(rows)
    now, late = runs[0], runs[1]
    assert np.abs(now[:, :2]).max() > 0.1  # the comparison covers a saccade
    np.testing.assert_array_equal(late[1:, :2], now[:-1, :2])
    assert not late[0, :2].any()
    np.testing.assert_array_equal(late[:, 2], now[:, 2])  # the burst node itself is not delayed
