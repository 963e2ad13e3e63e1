"""The Exudyn tree agrees with Pinocchio, the servos track commanded joint velocities, and the kept solver is the
same integration as a solve with more steps."""

from __future__ import annotations

import numpy as np
import pytest

from body.multibody import Multibody, ServoConfig
from body.robot import ARM_REST_DEG

DT = 0.01


@pytest.fixture(scope="module")
def q0(kin):
    return kin.full_q([0.0, 0.9], np.radians(ARM_REST_DEG))


def test_exudyn_hand_equals_pinocchio_along_a_trajectory(kin, q0):
    mb = Multibody(kin.model, q0, DT, sensor_frames={"hand": "hand_tcp"})
    rng = np.random.default_rng(1)
    qd = rng.uniform(-0.4, 0.4, kin.model.nq)
    q_ref = q0.copy()
    worst = 0.0
    moved = 0.0
    for k in range(150):
        if k % 50 == 0:
            qd = rng.uniform(-0.4, 0.4, kin.model.nq)
        mb.step(q_ref, qd)
        q_ref = q_ref + qd * DT
        pin_hand = kin.hand_position(mb.q)
        worst = max(worst, float(np.abs(mb.sensor_position("hand") - pin_hand).max()))
        moved = max(moved, float(np.linalg.norm(pin_hand - kin.hand_position(q0))))
    assert moved > 0.05  # it really went somewhere
    assert worst < 1e-6


def test_servos_track_commanded_joint_velocities(kin, q0):
    """Tolerance: after a 0.3 s transient, |qdot - qdot_cmd| < 2e-3 rad/s and |q - q_ref| < 1e-3 rad."""
    mb = Multibody(kin.model, q0, DT)
    qd = np.zeros(kin.model.nq)
    qd[kin.head_index] = [2.0, -1.0]
    qd[kin.arm_index] = [0.3, -0.3, 0.3, -0.2, 0.5, -0.5, 0.5]
    q_ref = q0.copy()
    for k in range(100):
        mb.step(q_ref, qd)
        q_ref = q_ref + qd * DT
        if k >= 30:
            assert np.abs(mb.qdot - qd).max() < 2e-3, (k, mb.qdot - qd)
            assert np.abs(mb.q - q_ref).max() < 1e-3, (k, mb.q - q_ref)


def test_gravity_compensation_holds_still(kin, q0):
    mb = Multibody(kin.model, q0, DT)
    for _ in range(50):
        mb.step(q0, np.zeros_like(q0))
    assert np.abs(mb.q - q0).max() < 1e-6
    # Without the feed-forward the same servo sags under gravity: the compensation is doing the work.
    mb2 = Multibody(kin.model, q0, DT)
    for _ in range(50):
        mb2.mbs.SetObjectParameter(mb2.tree, "jointForceVector", np.zeros_like(q0))
        mb2.solver.it.endTime = mb2.time + DT
        mb2.solver.SolveSteps(mb2.mbs, mb2.settings)
        mb2.time += DT
    assert np.abs(mb2.q - q0).max() > 1e-3


def test_kept_solver_matches_a_finer_solution_and_the_per_chunk_solve(kin, q0):
    qd = np.linspace(-0.5, 0.5, kin.model.nq)
    runs = {}
    for name, sub in (("kept", 2), ("fine", 40)):
        mb = Multibody(kin.model, q0, DT, ServoConfig(substeps=sub))
        q_ref = q0.copy()
        for _ in range(40):
            mb.step(q_ref, qd)
            q_ref = q_ref + qd * DT
        runs[name] = mb.q
    mb = Multibody(kin.model, q0, DT)
    q_ref = q0.copy()
    for _ in range(40):
        mb.step_reference(q_ref, qd)
        q_ref = q_ref + qd * DT
    runs["solve_dynamic"] = mb.q
    assert np.abs(runs["kept"] - runs["fine"]).max() < 5e-5
    # mbs.SolveDynamic restarts generalised-alpha every chunk: the same physics, less accurate.
    assert np.abs(runs["solve_dynamic"] - runs["fine"]).max() < 5e-3


def test_reset_restarts_time_and_state(kin, q0):
    mb = Multibody(kin.model, q0, DT)
    for _ in range(10):
        mb.step(q0, np.full_like(q0, 0.3))
    mb.set_state(q0, time=0.0)
    assert mb.time == 0.0 and np.abs(mb.q - q0).max() == 0.0
    mb.step(q0, np.zeros_like(q0))
    assert np.abs(mb.q - q0).max() < 1e-6 and abs(mb.time - DT) < 1e-12
