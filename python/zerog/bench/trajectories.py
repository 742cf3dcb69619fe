"""The bench's test and held-out trajectories: random Fourier series (eq. 10, corrected) that
start at rest and move every joint through a set fraction of its own limits.

The excitation design's random start scales all joints by one factor until the tightest limit
holds, so on an arm whose limits differ a lot (the paper's ±24° on joint 2 against ±180° on
joint 6) most joints hardly move; a wrist that stays inside its dry friction's stick band
tests nothing. Here each joint is scaled on its own: the signals are linear in the
coefficients, so scaling joint j's coefficients by s scales its excursion, velocity and
acceleration by s exactly.
"""

from __future__ import annotations

import math
from typing import Any, Dict

import numpy as np

from .._native import FourierTrajectory


def random_trajectory(
    limits: Dict[str, np.ndarray],
    fundamental: float,
    harmonics: int,
    fraction: float,
    seed: int,
    grid_points: int = 2000,
) -> Any:
    """A random trajectory from ``limits["start"]`` at rest (``q̇(0) = q̈(0) = 0``) whose
    excursions from the start toward each position limit, velocity and acceleration peak at
    ``fraction`` of the joint's room and limits on a grid of ``grid_points`` per period (``fraction``
    in (0, 1): between the grid points the peaks can only be higher by the grid's
    resolution, ``(2π H / grid_points)²/8 ≈ 1e-4`` relative for 5 harmonics)."""
    if not 0 < fraction < 1:
        raise ValueError(f"fraction: expected a number in (0, 1), got {fraction}")
    rng = np.random.default_rng(seed)
    start = np.asarray(limits["start"], float)
    dof = len(start)
    a = rng.uniform(-1, 1, (dof, harmonics))
    b = rng.uniform(-1, 1, (dof, harmonics))
    # Boundary conditions (15)-(17): q̇(0) = Σ a_l = 0, q̈(0) = w_f Σ l b_l = 0.
    a[:, 0] -= a.sum(axis=1)
    b[:, 0] -= (np.arange(1, harmonics + 1) * b).sum(axis=1)
    t = np.linspace(0.0, 2 * math.pi / fundamental, grid_points, endpoint=False)
    q, qd, qdd = FourierTrajectory.starting_at(fundamental, start, a, b).sample(t)
    low, high = np.asarray(limits["position"], float).T
    # Room on each side of the start, not beyond the limits.
    up = np.maximum((q - start).max(axis=0), 1e-300)
    down = np.maximum((start - q).max(axis=0), 1e-300)
    scale = np.min(
        [
            fraction * (high - start) / up,
            fraction * (start - low) / down,
            fraction * np.asarray(limits["velocity"], float) / np.abs(qd).max(axis=0),
            fraction * np.asarray(limits["acceleration"], float) / np.abs(qdd).max(axis=0),
        ],
        axis=0,
    )
    return FourierTrajectory.starting_at(fundamental, start, a * scale[:, None], b * scale[:, None])
