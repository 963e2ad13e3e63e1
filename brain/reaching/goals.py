"""Internally generated proprioceptive goals for learning (the paper's footnote 1).

The paper presents motor goals "from a grid that sampled the motor space over the table" in an ordered way instead
of goal babbling. The grid here is a small run-time list of hand positions (x, y) [m] in base_link, visited row by
row in a serpentine (boustrophedon) order, so that successive goals are neighbours and the hand moves only one cell
between two learning acts, as in the paper's Fig. 7.
"""

from __future__ import annotations

import numpy as np

#: Learning-grid spacings [m] the commands and the brain accept: 0.05 m is 117 learning acts (the paper's 0.10 m:
#: 35); above 0.4 m the 0.4 m deep workspace would get a single row of nodes.
GRID_SPACING_RANGE = (0.05, 0.4)
#: The workspace the learning grid covers, x and y [m] of base_link (the paper's table region).
WORKSPACE = ((0.40, 0.80), (-0.30, 0.30))


def grid_goals(
    spacing: float, x: tuple[float, float] = WORKSPACE[0], y: tuple[float, float] = WORKSPACE[1]
) -> list[tuple[float, float]]:
    """Grid nodes every ``spacing`` metres over [x0, x1] x [y0, y1] (both ends included), serpentine order."""
    if not spacing > 0:
        raise ValueError(f"grid spacing must be positive, got {spacing}")
    xs = np.arange(x[0], x[1] + 1e-9, spacing)
    ys = np.arange(y[0], y[1] + 1e-9, spacing)
    goals = []
    for i, gx in enumerate(xs):
        row = ys if i % 2 == 0 else ys[::-1]
        goals += [(round(float(gx), 6), round(float(gy), 6)) for gy in row]
    return goals
