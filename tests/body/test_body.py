"""Body: the step pipeline, command validation and clamping, the constant hand height, the package's imports."""

from __future__ import annotations

import logging
import subprocess
import sys

import numpy as np
import pytest

from body import Body, BodyConfig, load_scene
from body import model as M
from lookreach.interfaces import Command, Observation


def test_reset_gives_the_initial_observation(body):
    obs = body.reset()
    assert isinstance(obs, Observation) and obs.time == 0.0
    np.testing.assert_allclose(obs.hand_pos, [*body.config.initial_hand, M.HAND_HEIGHT], atol=1e-6)
    np.testing.assert_allclose(obs.head_q, body.config.initial_head, atol=1e-9)
    assert obs.image.shape == (240, 320, 3) and obs.intrinsics == body.intrinsics
    assert obs.image.std() > 5  # something is drawn


def test_step_moves_the_hand_at_the_commanded_velocity_and_keeps_the_height(body):
    body.reset()
    v = np.array([0.10, 0.15, 0.0])
    start = body.hand_position
    for _ in range(30):
        body.step(Command([0.0, 0.0], v), 0.01, render=False)
    mid = body.hand_position
    for _ in range(100):
        obs = body.step(Command([0.0, 0.0], v), 0.01, render=False)
    assert obs.time == pytest.approx(1.3)
    # After the start-up transient the hand moves at the commanded velocity (within 2 %) at the constant height.
    np.testing.assert_allclose((obs.hand_pos - mid) / 1.0, v, atol=0.02 * np.linalg.norm(v))
    assert abs(obs.hand_pos[2] - M.HAND_HEIGHT) < 1e-3
    assert np.linalg.norm(obs.hand_pos - start) > 0.2
    np.testing.assert_allclose(obs.hand_pos, body.kinematics.hand_position(body.q), atol=1e-12)


def test_height_returns_when_vz_stops(body):
    body.reset()
    for _ in range(50):
        body.step(Command([0, 0], [0.0, 0.0, 0.1]), render=False)
    assert body.hand_position[2] > M.HAND_HEIGHT + 0.04
    for _ in range(150):
        obs = body.step(Command([0, 0], [0.05, 0.0, 0.0]), render=False)
    assert abs(obs.hand_pos[2] - M.HAND_HEIGHT) < 1e-3


def test_head_moves_with_the_commanded_velocity(body):
    body.reset()
    for _ in range(50):
        obs = body.step(Command([0.4, -0.2], [0, 0, 0]), render=False)
    np.testing.assert_allclose(obs.head_q - np.array(body.config.initial_head), [0.2, -0.1], atol=2e-3)


def _moving(body) -> None:
    body.reset()
    for _ in range(60):
        body.step(Command([0.8, -0.5], [0.25, 0.25, 0.0]), render=False)


def _speeds(body, period, n: int) -> np.ndarray:
    """Max |qdot| of head and of arm after each of ``n`` calls of ``period()``."""
    kin = body.kinematics
    out = []
    for _ in range(n):
        period()
        qd = body.multibody.qdot
        out.append((np.abs(qd[kin.head_index]).max(), np.abs(qd[kin.arm_index]).max()))
    return np.array(out)


def _rest_period(speeds: np.ndarray, tol: float = 0.01) -> int:
    """The first period from which the speed stays below ``tol``."""
    above = np.flatnonzero(speeds >= tol)
    return int(above[-1]) + 1 if above.size else 0


def test_hold_brings_head_and_arm_to_rest_sooner_than_a_zero_command(body):
    _moving(body)
    held = _speeds(body, lambda: body.hold(render=False), 40)
    _moving(body)
    zero = _speeds(body, lambda: body.step(Command([0, 0], [0, 0, 0]), render=False), 40)
    head_hold, arm_hold = _rest_period(held[:, 0]), _rest_period(held[:, 1])
    # At rest within 200 ms; a zero command rings the head down about twice as long and the IK's null-space task
    # keeps the arm moving.
    assert head_hold <= 10 and arm_hold <= 20, (head_hold, arm_hold)
    assert _rest_period(zero[:, 0]) > head_hold and _rest_period(zero[:, 1]) > arm_hold
    assert held[-10:].max() < 1e-3


def test_a_hold_then_a_step_carries_on_from_the_held_posture(body):
    _moving(body)
    for _ in range(30):
        obs = body.hold(render=False)
    before = obs.hand_pos
    for _ in range(20):
        obs = body.step(Command([0, 0], [0, 0, 0]), render=False)
    # No jump back to where the hand was going when it stopped (the hand reference follows the hold).
    assert np.linalg.norm(obs.hand_pos - before) < 2e-3
    for _ in range(30):
        obs = body.step(Command([0, 0], [0.1, 0, 0]), render=False)
    assert obs.hand_pos[0] - before[0] > 0.02


@pytest.mark.parametrize(
    "head, hand, reason",
    [
        ([np.nan, 0.0], [0.0, 0.0, 0.0], "head_velocity:non_finite"),
        ([0.0, 0.0], [0.0, np.inf, 0.0], "hand_velocity:non_finite"),
        ([0.0, 0.0, 0.0], [0.0, 0.0, 0.0], "head_velocity:wrong_length"),
        ([0.0, 0.0], [0.1, 0.0], "hand_velocity:wrong_length"),
        ([0.0, 0.0], "fast", "hand_velocity:not_numeric"),
    ],
)
def test_raw_commands_with_bad_values_are_rejected(body, caplog, head, hand, reason):
    body.reset()
    before = body.rejected[reason]
    q0 = body.q.copy()
    with caplog.at_level(logging.WARNING, logger="body.robot"):
        for _ in range(5):
            obs = body.step_raw(head, hand, 0.01, render=False)
    assert body.rejected[reason] == before + 5
    assert any("rejected" in r.getMessage() for r in caplog.records)
    assert np.all(np.isfinite(obs.arm_q)) and np.all(np.isfinite(obs.head_q))
    assert np.abs(body.q - q0).max() < 1e-4  # zero velocity: nothing moved


def test_good_raw_command_half_of_a_bad_one_still_applies(body):
    body.reset()
    for _ in range(20):
        body.step_raw([0.5, 0.0], [np.nan, 0, 0], render=False)
    assert body.head_q[0] == pytest.approx(0.1, abs=2e-3)


def test_out_of_limit_commands_are_clamped(body):
    body.reset()
    vmax = body.kinematics.velocity_limit[body.kinematics.head_index]
    n = body.clamped["head_velocity"]
    for _ in range(10):
        body.step_raw([100.0, 0.0], [0.0, 0.0, 0.0], render=False)
    assert body.clamped["head_velocity"] == n + 10
    assert body.head_q[0] <= 10 * 0.01 * vmax[0] + 1e-3
    # Against the pan limit: held at the limit, never beyond.
    for _ in range(100):
        body.step_raw([100.0, 0.0], [0.0, 0.0, 0.0], render=False)
        assert body.q_ref[body.kinematics.head_index[0]] <= body.kinematics.upper[body.kinematics.head_index[0]]
    assert body.head_q[0] <= body.kinematics.upper[body.kinematics.head_index[0]] + 1e-3
    # The hand speed is clamped to max_hand_speed.
    body.reset()
    n = body.clamped["hand_speed"]
    for _ in range(60):
        body.step_raw([0.0, 0.0], [50.0, 0.0, 0.0], render=False)
    assert body.clamped["hand_speed"] == n + 60
    assert body.hand_position[0] - body.config.initial_hand[0] < 60 * 0.01 * body.config.max_hand_speed + 1e-3


def _hand_path(body, commands) -> np.ndarray:
    """Hand positions after each of ``commands`` (hand velocities), from the initial posture."""
    body.reset()
    return np.array([body.step(Command([0, 0], v), render=False).hand_pos for v in commands])


def _peak_accel(path: np.ndarray, dt: float = 0.01) -> float:
    return float(np.linalg.norm(np.diff(path, 2, axis=0), axis=1).max() / dt**2)


def test_a_step_in_the_hand_command_is_followed_as_a_ramp(body):
    """A jump from rest to 0.4 m/s and a reversal to -0.4 m/s: the velocity the body follows changes by at most
    max_hand_accel dt a period. The servos' tracking adds to the hand's measured acceleration (it rings at both
    corners of a ramp), so that stays within twice the limit; without the limit the same commands accelerate the
    hand more than twice as hard again."""
    a_max, dt = body.config.max_hand_accel, body.config.dt
    v = np.array([0.0, 0.4, 0.0])
    commands = [v] * 40 + [-v] * 60
    n = body.clamped["hand_accel"]
    path = _hand_path(body, commands)
    ramp_up, ramp_back = int(np.ceil(0.4 / (a_max * dt))), int(np.ceil(0.8 / (a_max * dt)))
    # Each period of a ramp is limited (its last one may just fit within the step).
    assert ramp_up + ramp_back - 2 <= body.clamped["hand_accel"] - n <= ramp_up + ramp_back
    peak = _peak_accel(path)
    assert peak < 2 * a_max
    # After each ramp the hand moves at the commanded velocity (within 2 %).
    np.testing.assert_allclose((path[39] - path[29]) / (10 * dt), v, atol=0.02 * 0.4)
    np.testing.assert_allclose((path[99] - path[89]) / (10 * dt), -v, atol=0.02 * 0.4)
    unlimited = Body(BodyConfig(max_hand_accel=1e6), scene=body.scene)
    assert _peak_accel(_hand_path(unlimited, commands)) > 2 * peak


def test_pushing_against_a_side_of_the_reference_box_leaves_the_acceleration_limit_alone(body):
    """Held against the box's side the hand comes to rest there. Once it rests, the push is counted as a clamp of the
    bounds every period but no longer as one of the acceleration (what cannot be followed is dropped before the
    limit), and leaving the side ramps up from rest."""
    body.reset()
    low = body.config.hand_bounds[1][0]
    push = Command([0, 0], [0.0, -0.5, 0.0])
    for _ in range(100):  # 0.3 s to the side, then the servos ring down
        body.step(push, render=False)
    n_acc, n_box = body.clamped["hand_accel"], body.clamped["hand_bounds"]
    for _ in range(100):
        body.step(push, render=False)
    assert body.hand_ref[1] == low and abs(body.hand_position[1] - low) < 1e-3
    assert body.clamped["hand_bounds"] - n_box == 100
    assert body.clamped["hand_accel"] == n_acc
    for _ in range(30):
        body.step(Command([0, 0], [0.0, 0.3, 0.0]), render=False)
    assert 2 <= body.clamped["hand_accel"] - n_acc <= 3  # 0 -> 0.3 m/s in three periods of at most 0.1 m/s
    assert body.hand_position[1] > low + 0.05


@pytest.mark.parametrize("axis, side", [(0, 1), (1, 0), (2, 0)])
def test_the_hand_slows_down_into_a_side_of_the_reference_box(body, axis, side):
    """Driven at full speed into a side, the hand slows down and comes to rest there. The velocity it follows used to
    drop from 0.5 m/s to 0 in one period (50 m/s^2), and the hand was measured at 25-36 m/s^2. It now ramps down within
    the acceleration limit, with a last step where the hand, a few millimetres ahead of its reference, reaches the side
    first (up to ~1.8x). The hand stays within twice the limit, as for any ramp (the servos ring)."""
    body.reset()
    cfg = body.config
    a_max, dt, bound = cfg.max_hand_accel, cfg.dt, cfg.hand_bounds[axis][side]
    v = np.zeros(3)
    v[axis] = cfg.max_hand_speed * (1.0 if side else -1.0)
    followed, path = [], []
    for _ in range(400):
        body.step(Command([0, 0], v), render=False)
        followed.append(body._hand_v.copy())  # the velocity the reference moved with this period
        path.append(body.hand_position.copy())
    followed = np.array(followed)
    assert np.abs(followed[:, axis]).max() == pytest.approx(cfg.max_hand_speed)  # it got to full speed first
    assert np.linalg.norm(np.diff(followed, axis=0), axis=1).max() < 2 * a_max * dt
    assert _peak_accel(np.array(path)) < 2 * a_max
    assert body.hand_ref[axis] == bound and abs(path[-1][axis] - bound) < 1e-3
    assert body.clamped["hand_bounds"] > 0


def test_the_hand_still_slows_down_into_a_side_when_the_command_turns_there(body):
    """At full speed along x, 12 mm before the side the command turns by 45 deg: the acceleration limit scales the
    whole jump, which slowed x by less than the braking needed (x then stopped at the side at once: 21 m/s^2
    followed); x still comes down by the limit a period."""
    body.reset()
    cfg = body.config
    side = cfg.hand_bounds[0][1]
    followed, path = [], []
    for _ in range(300):
        turned = body.hand_ref[0] >= side - 0.012
        v = np.array([0.5, 0.5, 0.0]) / np.sqrt(2) if turned else np.array([0.5, 0.0, 0.0])
        body.step(Command([0, 0], v), render=False)
        followed.append(body._hand_v.copy())
        path.append(body.hand_position.copy())
    followed = np.array(followed)
    assert np.linalg.norm(np.diff(followed, axis=0), axis=1).max() < 2 * cfg.max_hand_accel * cfg.dt
    assert _peak_accel(np.array(path)) < 2 * cfg.max_hand_accel
    assert side - 0.01 < body.hand_ref[0] <= side and path[-1][1] - path[0][1] > 0.5  # at the side, on along y


@pytest.mark.parametrize("value", [0.0, -1.0, float("nan"), float("inf")])
def test_a_hand_limit_that_is_no_positive_number_is_refused(value):
    with pytest.raises(ValueError, match="max_hand_accel"):
        BodyConfig(max_hand_accel=value)
    with pytest.raises(ValueError, match="max_hand_speed"):
        BodyConfig(max_hand_speed=value)


def test_arm_joint_limits_hold_when_pushed_out_of_reach(body):
    body.reset()
    kin = body.kinematics
    for _ in range(300):
        body.step(Command([0, 0], [0.5, 0.0, 0.0]), render=False)
        a = kin.arm_index
        assert np.all(body.q_ref[a] <= kin.upper[a]) and np.all(body.q_ref[a] >= kin.lower[a])
    assert np.all(body.arm_q <= kin.upper[kin.arm_index] + 1e-3)
    assert np.all(body.arm_q >= kin.lower[kin.arm_index] - 1e-3)


def test_dt_must_be_whole_periods(body):
    body.reset()
    obs = body.step(Command(), 0.03, render=False)
    assert obs.time == pytest.approx(0.03)
    with pytest.raises(ValueError, match="multiple"):
        body.step(Command(), 0.015)
    with pytest.raises(TypeError):
        body.step(np.zeros(5))


def test_observe_and_scene_api(body):
    body.reset()
    obs = body.observe(render=True)
    assert obs.time == 0.0
    name = body.scene.add(load_scene("one").objects[0].__class__("probe", "cyan", "sphere", 0.05, (0.6, -0.1)))
    img = body.observe(render=True).image
    assert (img != obs.image).any()
    body.scene.remove(name)


def test_deterministic():
    a = Body(BodyConfig(render=False), scene=load_scene("one"))
    b = Body(BodyConfig(render=False), scene=load_scene("one"))
    for k in range(50):
        cmd = Command([0.3 * np.sin(k / 7), 0.1], [0.1, -0.05 * np.cos(k / 5), 0.0])
        oa, ob = a.step(cmd), b.step(cmd)
    assert np.array_equal(oa.arm_q, ob.arm_q) and np.array_equal(oa.head_q, ob.head_q)


def test_body_imports_neither_brain_nor_zenoh():
    code = (
        "import sys, body; from body import Body, load_scene;"
        "Body(scene=load_scene('three')).step_raw([0,0],[0,0,0]);"
        "import body.cli; bad = [m for m in sys.modules if m.split('.')[0] in ('brain', 'zenoh', 'bridge')];"
        "print(bad); sys.exit(1 if bad else 0)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr


def test_cli_import_is_light():
    code = (
        "import sys, argparse, body.cli; p = argparse.ArgumentParser(); body.cli.register(p.add_subparsers());"
        "heavy = [m for m in ('exudyn', 'pinocchio', 'cv2') if m in sys.modules]; print(heavy);"
        "sys.exit(1 if heavy else 0)"
    )
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0, r.stdout + r.stderr
