"""Arm movement by the attractor dynamics of the heading direction (paper Eq. (3); Bicho, Mallet & Schoener 2000).

The hand moves in the table plane (its height is held by the body). Its heading phi [rad] is a dynamical variable,
integrated once per control step:

    tau dphi/dt = -lambda_tar sin(phi - psi_tar)
                  + sum_obs lambda_obs (phi - psi_obs) exp(-(phi - psi_obs)^2 / (2 sigma_obs^2))
                  + tau sqrt(Q) xi(t)

    lambda_obs = beta1 exp(-d_obs / beta2),   sigma_obs = atan(tan(dtheta) + R / (R + d_obs))

psi_tar is the direction from the hand to the target, psi_obs and d_obs the direction to and the distance from an
obstacle (distance between the surfaces of hand and obstacle), R the hand's radius, dtheta the obstacle's angular
half-width. The target term is an attractor at psi_tar, each obstacle term a repeller of range sigma_obs whose
strength decays with distance; xi is Gaussian white noise of strength Q (``heading_noise`` = sqrt(Q)), which, as in
Bicho et al., takes the heading off a repeller's unstable fixed point when an obstacle sits exactly on the line to
the target (without it a perfectly symmetric layout would drive the hand straight into the post).

The speed v is a dynamical variable too (the path-velocity dynamics of Bicho, Mallet & Schoener), relaxing to a
desired speed set by the distance to the target and the "move hand" intention's output u:

    tau_speed dv/dt = -(v - V),   V = min(v_max, d / tau_v) u

so a movement exists only while the intention is on, starts and stops without a jump in velocity (a real arm cannot
follow one; the onset of a reach asked for 17 m/s^2 when v followed u directly), and arrives without overshoot
(tau_speed <= tau_v / 4 keeps the approach d'' tau_speed + d' + d / tau_v = 0 overdamped). The velocity
(v cos phi, v sin phi, 0) is what the brain publishes; the body's IK turns it into joint velocities.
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
    tau_v: float = 0.25  # desired speed d / tau_v near the target [s]
    # Time constant of the speed dynamics [s]: the fastest change of speed asked for is v_max / tau_speed (5 m/s^2).
    # At most tau_v / 4, or the hand overshoots the target.
    tau_speed: float = 0.05
    tolerance: float = 0.005  # the hand is "at the target" within this distance [m]
    max_substep: float = 0.005  # Euler sub-step of phi [s] (keeps dt lambda / tau small)
    # sqrt(Q) of the heading's noise [rad / sqrt(s)] (Euler-Maruyama): heading std ~ sqrt(Q tau / (2 lambda_tar)),
    # 0.27 deg, while it follows the target. In the arm alone with a post exactly on the line (10 seeds), the hand's
    # surface kept 1.35-2.23 cm from the post's; 0.01 kept >= 0.8 cm, 0.003 >= 0.2 cm, none -7.0 cm (straight through).
    heading_noise: float = 0.03


#: Below this speed [m/s] the hand is at rest: the speed is set to zero, so that a resting arm commands exactly zero
#: (the relaxation alone only approaches it).
REST_SPEED = 1e-6


def wrap(a: float) -> float:
    """Angle into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


class HeadingDynamics:
    """The heading phi and the speed v of Eq. (3) and their integration; ``step`` returns the hand velocity (a
    3-vector in the table plane, vz = 0), and ``at_target`` / ``distance`` say where the hand stands."""

    def __init__(self, params: ArmParams | None = None, rng: np.random.Generator | None = None):
        """``rng``: the heading noise's generator (its owner seeds it; default seed 0)."""
        self.p = params or ArmParams()
        if not (math.isfinite(self.p.heading_noise) and self.p.heading_noise >= 0):
            raise ValueError(f"ArmParams.heading_noise must be >= 0 [rad/sqrt(s)], got {self.p.heading_noise!r}")
        self.rng = rng if rng is not None else np.random.default_rng(0)
        if not 0.0 < self.p.tau_speed <= self.p.tau_v / 4.0:
            raise ValueError(
                f"ArmParams.tau_speed must be in (0, tau_v / 4] = (0, {self.p.tau_v / 4.0:g}] s (else the hand "
                f"overshoots its target), got {self.p.tau_speed!r}"
            )
        self.phi = 0.0
        self.speed = 0.0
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
        """Integrate phi and v over dt towards ``target_xy``; the desired speed is scaled by ``drive`` in [0, 1] (the
        intention's output). Without a target (None or NaN) the heading holds and the speed relaxes to rest."""
        p = self.p
        hand = np.asarray(hand_xy, float)
        if target_xy is None or not np.isfinite(target_xy).all():
            desired = 0.0
            self.at_target = False
            self.distance = math.nan
        else:
            delta = np.asarray(target_xy, float) - hand
            d = float(math.hypot(delta[0], delta[1]))
            self.distance = d
            psi_tar = math.atan2(delta[1], delta[0])
            n = max(1, math.ceil(dt / p.max_substep))
            h = dt / n
            kick = p.heading_noise * math.sqrt(h)
            for _ in range(n):
                noise = kick * float(self.rng.standard_normal()) if kick else 0.0
                self.phi = wrap(self.phi + h * self.rate(self.phi, psi_tar, hand, obstacles) + noise)
            desired = min(p.v_max, d / p.tau_v) * max(0.0, min(1.0, drive))
            self.at_target = d < p.tolerance
        # Exact over the period for a desired speed held constant over it (stable for any dt).
        self.speed = desired + (self.speed - desired) * math.exp(-dt / p.tau_speed)
        if self.speed < REST_SPEED and desired == 0.0:
            self.speed = 0.0
        self.velocity[0] = self.speed * math.cos(self.phi)
        self.velocity[1] = self.speed * math.sin(self.phi)
        self.velocity[2] = 0.0
        return self.velocity
