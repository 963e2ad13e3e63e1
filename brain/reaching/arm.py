"""Arm movement by the attractor dynamics of the heading direction (paper Eq. (3); Bicho, Mallet & Schoener 2000).

The hand moves in the table plane (its height is held by the body). Its heading phi [rad] is a dynamical variable,
integrated once per control step:

    tau dphi/dt = -lambda_tar sin(phi - psi_tar)
                  + sum_obs lambda_obs (phi - psi_obs) exp(-(phi - psi_obs)^2 / (2 sigma_obs^2))

    lambda_obs = beta1 exp(-d_obs / beta2),   sigma_obs = atan(tan(dtheta) + R / (R + d_obs))

psi_tar is the direction from the hand to the target, psi_obs and d_obs the direction to and the distance from an
obstacle (distance between the surfaces of hand and obstacle), R the hand's radius, dtheta the obstacle's angular
half-width. The target term is an attractor at psi_tar, each obstacle term a repeller of range sigma_obs whose
strength decays with distance. The speed relaxes with the distance to the target, v = min(v_max, d / tau_v), times
the "move hand" intention's output (a movement exists only while the intention is on), so the hand arrives without
overshoot. The velocity (v cos phi, v sin phi, 0) is what the brain publishes; the body's IK turns it into joint
velocities.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np


@dataclass(frozen=True)
class Obstacle:
    """An obstacle in the table plane: centre (x, y) [m] and radius [m]."""

    x: float
    y: float
    radius: float = 0.03


@dataclass(frozen=True)
class ArmParams:
    tau: float = 0.05  # time constant of the heading dynamics [s]
    lambda_tar: float = 1.0  # strength of the target attractor
    beta1: float = 3.0  # obstacle repeller strength at contact
    # Decay length of the repeller strength with distance [m]. With a post right on the straight line the heading
    # sits on the repeller's unstable fixed point until the repulsion outgrows the target's attraction: the longer
    # the decay, the earlier the hand turns off. Over 6 layouts x 5 maps the smallest clearance was 0.49 cm with
    # 0.10 m (5 cm left ~1 cm), 1.26 cm with 0.13 m, errors the same; beta1 = 5 instead left 5 of 30 targets
    # unreached (docs/history.md).
    beta2: float = 0.13
    dtheta: float = 0.35  # angular half-width of an obstacle as seen by the hand [rad]
    hand_radius: float = 0.04  # R [m]
    v_max: float = 0.25  # [m/s]
    tau_v: float = 0.25  # speed relaxation: v = d / tau_v near the target [s]
    tolerance: float = 0.005  # the hand is "at the target" within this distance [m]
    max_substep: float = 0.005  # Euler sub-step of phi [s] (keeps dt lambda / tau small)


def wrap(a: float) -> float:
    """Angle into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class HeadingDynamics:
    """phi and its integration; ``step`` returns the planar hand velocity and whether the hand is at the target."""

    def __init__(self, params: ArmParams | None = None):
        self.p = params or ArmParams()
        self.phi = 0.0
        self.velocity = np.zeros(3)
        self.at_target = False
        self.distance = math.nan

    def rate(self, phi: float, psi_tar: float, hand: np.ndarray, obstacles) -> float:
        """dphi/dt of Eq. (3)."""
        p = self.p
        f = -p.lambda_tar * math.sin(phi - psi_tar)
        for ob in obstacles:
            dx, dy = ob.x - hand[0], ob.y - hand[1]
            d = max(0.0, math.hypot(dx, dy) - ob.radius - p.hand_radius)
            psi = math.atan2(dy, dx)
            lam = p.beta1 * math.exp(-d / p.beta2)
            sigma = math.atan(math.tan(p.dtheta) + p.hand_radius / (p.hand_radius + d))
            e = wrap(phi - psi)
            f += lam * e * math.exp(-(e * e) / (2.0 * sigma * sigma))
        return f / p.tau

    def step(self, dt: float, hand_xy, target_xy, drive: float, obstacles=()) -> np.ndarray:
        """Integrate phi over dt towards ``target_xy`` (None or NaN: no target, hold still); the velocity is scaled
        by ``drive`` in [0, 1] (the intention's output)."""
        p = self.p
        hand = np.asarray(hand_xy, float)
        if target_xy is None or not np.isfinite(target_xy).all():
            self.velocity[:] = 0.0
            self.at_target = False
            self.distance = math.nan
            return self.velocity
        delta = np.asarray(target_xy, float) - hand
        d = float(math.hypot(delta[0], delta[1]))
        self.distance = d
        psi_tar = math.atan2(delta[1], delta[0])
        n = max(1, math.ceil(dt / p.max_substep))
        h = dt / n
        for _ in range(n):
            self.phi = wrap(self.phi + h * self.rate(self.phi, psi_tar, hand, obstacles))
        v = min(p.v_max, d / p.tau_v) * max(0.0, min(1.0, drive))
        self.velocity[0] = v * math.cos(self.phi)
        self.velocity[1] = v * math.sin(self.phi)
        self.velocity[2] = 0.0
        self.at_target = d < p.tolerance
        return self.velocity
