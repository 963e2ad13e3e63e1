"""Eq. (3): the heading converges to the target direction, the hand reaches the target, obstacles are avoided."""

from __future__ import annotations

import math

import numpy as np
import pytest

from brain.reaching import ArmParams, HeadingDynamics, Obstacle, grid_goals
from brain.reaching.arm import wrap

QUIET = ArmParams(heading_noise=0.0)  # the deterministic part of Eq. (3), for properties exact without noise


def _drive(arm: HeadingDynamics, start, target, obstacles=(), dt=0.01, steps=1500):
    hand = np.array(start, float)
    path = [hand.copy()]
    for _ in range(steps):
        v = arm.step(dt, hand, target, 1.0, obstacles)
        hand = hand + v[:2] * dt
        path.append(hand.copy())
        if arm.at_target:
            break
    return np.array(path)


def test_heading_relaxes_to_the_target_direction_from_any_start():
    for phi0 in (-3.0, -1.0, 0.5, 2.9):
        arm = HeadingDynamics(QUIET)
        arm.phi = phi0
        for _ in range(100):  # 1 s, with zero drive: only the heading moves
            arm.step(0.01, (0.5, 0.0), (0.5, 0.3), 0.0)
        assert abs(wrap(arm.phi - math.pi / 2)) < 1e-3
        assert np.allclose(arm.velocity, 0.0)


def test_hand_reaches_the_target_and_slows_down_near_it():
    arm = HeadingDynamics()
    path = _drive(arm, (0.45, -0.2), (0.7, 0.15))
    assert arm.at_target
    assert np.linalg.norm(path[-1] - (0.7, 0.15)) < ArmParams().tolerance
    speeds = np.linalg.norm(np.diff(path, axis=0), axis=1) / 0.01
    assert speeds.max() <= ArmParams().v_max + 1e-9
    assert speeds[-1] < 0.5 * speeds.max()  # relaxation: slow at arrival


def test_hand_goes_around_an_obstacle_on_the_straight_line():
    start, target = (0.45, 0.0), (0.80, 0.0)
    ob = Obstacle(0.62, 0.005, 0.03)
    straight = _drive(HeadingDynamics(), start, target)
    clearance_straight = np.min(np.hypot(straight[:, 0] - ob.x, straight[:, 1] - ob.y))
    assert clearance_straight < ob.radius  # without the obstacle term the line goes through it
    arm = HeadingDynamics()
    path = _drive(arm, start, target, obstacles=[ob])
    assert arm.at_target
    clearance = np.min(np.hypot(path[:, 0] - ob.x, path[:, 1] - ob.y))
    assert clearance > ob.radius + 0.5 * ArmParams().hand_radius


def test_a_post_right_on_the_line_is_passed_with_room_to_spare():
    """The hard case of Eq. (3): the heading already points at the target and the post sits on the line, so the
    heading starts on the repeller's unstable fixed point and only a sub-millimetre asymmetry (here the target 0.1 mm
    off the line; in the robot the read-out and the arm's motion) turns it off. The repeller must outgrow the target's
    attraction early enough for the hand's surface to stay 1 cm from the post's."""
    start, target = np.array([0.55, -0.40]), np.array([0.60, 0.15])
    line = (target - start) / np.linalg.norm(target - start)
    mid = (start + target) / 2
    ob = Obstacle(mid[0], mid[1], 0.03)
    arm = HeadingDynamics()
    arm.phi = math.atan2(line[1], line[0])
    path = _drive(arm, start, target + 1e-4 * np.array([-line[1], line[0]]), obstacles=[ob], steps=3000)
    assert arm.at_target
    gap = np.min(np.hypot(path[:, 0] - ob.x, path[:, 1] - ob.y)) - ob.radius - ArmParams().hand_radius
    assert gap > 0.01, gap


def _on_the_line(params: ArmParams, seed: int) -> float:
    """The gap [m] between the hand's and the post's surfaces on a reach with the post exactly half way on the line
    and the heading on the line from the start: the repeller's unstable fixed point, with no asymmetry at all."""
    start, target = np.array([0.55, -0.40]), np.array([0.60, 0.15])
    line = (target - start) / np.linalg.norm(target - start)
    ob = Obstacle(*((start + target) / 2), 0.03)
    arm = HeadingDynamics(params, rng=np.random.default_rng(seed))
    arm.phi = math.atan2(line[1], line[0])
    path = _drive(arm, start, target, obstacles=[ob], steps=3000)
    assert arm.at_target
    return float(np.min(np.hypot(path[:, 0] - ob.x, path[:, 1] - ob.y)) - ob.radius - params.hand_radius)


def test_the_heading_noise_takes_the_hand_round_a_post_exactly_on_the_line():
    """Without noise nothing breaks the symmetry and the hand goes straight through the post; the heading's noise
    (as in Bicho et al.) takes it off the repeller in time, to one side or the other, for every seed."""
    assert _on_the_line(QUIET, 0) < -0.05
    gaps = [_on_the_line(ArmParams(), seed) for seed in range(10)]
    assert min(gaps) > 0.005 and np.median(gaps) > 0.01, gaps


def test_the_heading_noise_is_reproducible_from_its_generator():
    paths = [_drive(HeadingDynamics(rng=np.random.default_rng(7)), (0.45, -0.2), (0.7, 0.15)) for _ in range(2)]
    other = _drive(HeadingDynamics(rng=np.random.default_rng(8)), (0.45, -0.2), (0.7, 0.15))
    assert np.array_equal(paths[0], paths[1])
    assert not np.array_equal(paths[0], other)
    with pytest.raises(ValueError, match="heading_noise"):
        HeadingDynamics(ArmParams(heading_noise=-0.1))


def test_learning_goals_are_a_serpentine_grid_over_the_workspace():
    goals = grid_goals(0.10)
    assert len(goals) == 5 * 7
    steps = np.linalg.norm(np.diff(np.array(goals), axis=0), axis=1)
    assert np.allclose(steps, 0.10)  # successive goals are neighbours
    assert min(g[0] for g in goals) == 0.40 and max(g[0] for g in goals) == 0.80
    assert min(g[1] for g in goals) == -0.30 and max(g[1] for g in goals) == 0.30


def test_speed_starts_and_stops_without_a_jump():
    """The speed dynamics: the intention switching on or off (drive 0 -> 1 -> 0 in one period) changes the commanded
    velocity by at most v_max dt / tau_speed per period, and the hand comes to rest after the switch-off."""
    p = ArmParams()
    arm = HeadingDynamics()
    hand, target, dt = np.array([0.45, 0.0]), (0.75, 0.0), 0.01
    velocities = []
    for k in range(120):
        v = arm.step(dt, hand, target, 1.0 if k < 60 else 0.0)
        hand = hand + v[:2] * dt
        velocities.append(v[:2].copy())
    speeds = np.linalg.norm(velocities, axis=1)
    jumps = np.linalg.norm(np.diff(np.vstack([[0.0, 0.0], velocities]), axis=0), axis=1)
    assert jumps.max() <= p.v_max * dt / p.tau_speed + 1e-9
    assert speeds[59] > 0.9 * p.v_max  # it does get up to speed
    assert speeds[-1] < 1e-3 * p.v_max  # and relaxes to rest once the intention is off


def test_speed_relaxes_to_rest_when_the_target_is_lost():
    arm = HeadingDynamics()
    for _ in range(50):
        arm.step(0.01, (0.45, 0.0), (0.75, 0.0), 1.0)
    moving = arm.speed
    arm.step(0.01, (0.45, 0.0), (math.nan, math.nan), 1.0)
    assert 0.0 < arm.speed < moving  # no jump to zero
    for _ in range(100):
        arm.step(0.01, (0.45, 0.0), None, 1.0)
    assert arm.speed < 1e-6 and not arm.at_target


def _approach(arm: HeadingDynamics, start, target, steps=400, dt=0.01) -> np.ndarray:
    """Distance to the target, period by period, driving on after arrival."""
    hand, target = np.array(start, float), np.array(target, float)
    d = []
    for _ in range(steps):
        hand = hand + arm.step(dt, hand, target, 1.0)[:2] * dt
        d.append(np.linalg.norm(hand - target))
    return np.array(d)


def test_the_approach_does_not_overshoot():
    """tau_speed <= tau_v / 4 keeps the approach overdamped: the distance to the target never grows and ends at
    rest on the target. A longer time constant (past the check, as a counter-example) overshoots, the heading turns
    round and the hand circles the target."""
    d = _approach(HeadingDynamics(QUIET), (0.45, -0.2), (0.7, 0.15))
    assert np.all(np.diff(d) <= 1e-12) and d[-1] < 1e-4
    slow = HeadingDynamics(QUIET)
    slow.p = ArmParams(tau_speed=0.1, heading_noise=0.0)
    d = _approach(slow, (0.45, -0.2), (0.7, 0.15))
    assert np.diff(d).max() > 1e-3 and d[-1] > ArmParams().tolerance


def test_a_speed_time_constant_that_would_overshoot_is_refused():
    with pytest.raises(ValueError, match="tau_speed"):
        HeadingDynamics(ArmParams(tau_speed=0.1))
    with pytest.raises(ValueError, match="tau_speed"):
        HeadingDynamics(ArmParams(tau_speed=0.0))
