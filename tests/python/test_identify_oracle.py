"""Independent check of zerog-identify's base parameters of the KR210: Pinocchio's joint-torque
regressor plus the armature and friction columns, and numpy's linear algebra.

- numpy's SVD rank of W: 52 base parameters (the paper's eq. 7), of which 36 inertial (the rank
  of the 60 inertial columns alone);
- the independent columns chosen greedily in zerog's column order (m, mx, my, mz, Ixx, Ixy,
  Ixz, Iyy, Iyz, Izz, Ia, fc, fv per link) agree with crates/identify's, recorded in
  crates/identify/tests/data/kr210_base_columns.json (the Rust test checks the same file);
- the rank and the columns are the same on two independent random sample sets.
"""
import json
from pathlib import Path

import numpy as np
import pinocchio as pin

ROOT = Path(__file__).resolve().parents[2]
URDF = ROOT / "crates/dynamics/data/kr210l150.urdf"
FIXTURE = ROOT / "crates/identify/tests/data/kr210_base_columns.json"
NAMES = ["m", "mx", "my", "mz", "Ixx", "Ixy", "Ixz", "Iyy", "Iyz", "Izz", "Ia", "fc", "fv"]
# Pinocchio's inertial order m, mx, my, mz, Ixx, Ixy, Iyy, Ixz, Iyz, Izz into zerog's.
PIN_TO_ZEROG = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]
TOLERANCE = 1e-8  # relative, on unit-norm columns, as zerog's default


def observation_matrix(seed, samples=300):
    model = pin.buildModelFromUrdf(str(URDF))
    data = model.createData()
    n = model.nv
    assert n == 6
    rng = np.random.default_rng(seed)
    low = np.where(np.isfinite(model.lowerPositionLimit), model.lowerPositionLimit, -np.pi)
    high = np.where(np.isfinite(model.upperPositionLimit), model.upperPositionLimit, np.pi)
    rows = []
    for _ in range(samples):
        q = rng.uniform(low, high)
        qd = rng.uniform(-2.0, 2.0, n)
        qdd = rng.uniform(-5.0, 5.0, n)
        y = pin.computeJointTorqueRegressor(model, data, q, qd, qdd)
        w = np.zeros((n, 13 * n))
        for link in range(n):
            w[:, 13 * link : 13 * link + 10] = y[:, 10 * link : 10 * link + 10][:, PIN_TO_ZEROG]
            w[link, 13 * link + 10] = qdd[link]
            w[link, 13 * link + 11] = np.sign(qd[link])
            w[link, 13 * link + 12] = qd[link]
        rows.append(w)
    return np.vstack(rows)


def normalised(w):
    norms = np.linalg.norm(w, axis=0)
    excited = norms > TOLERANCE * norms.max()
    return w[:, excited] / norms[excited], np.flatnonzero(excited)


def numeric_rank(w):
    a, _ = normalised(w)
    s = np.linalg.svd(a, compute_uv=False)
    return int(np.sum(s > TOLERANCE * s[0]))


def greedy_in_order(w):
    """Columns kept in order when not in the span of those kept before (twice-projected
    Gram-Schmidt on unit-norm columns)."""
    a, index = normalised(w)
    basis = np.zeros((a.shape[0], 0))
    kept = []
    for k in range(a.shape[1]):
        r = a[:, k].copy()
        for _ in range(2):
            r -= basis @ (basis.T @ r)
        if np.linalg.norm(r) > TOLERANCE:
            basis = np.column_stack([basis, r / np.linalg.norm(r)])
            kept.append(int(index[k]))
    return kept


def inertial_columns():
    return [c for c in range(78) if c % 13 < 10]


def test_kr210_has_52_base_parameters_36_inertial():
    w = observation_matrix(seed=1)
    assert numeric_rank(w) == 52
    assert numeric_rank(w[:, inertial_columns()]) == 36
    # numpy's QR on the same unit-norm columns: 52 diagonal entries above the tolerance
    # once the columns are ordered as the greedy choice keeps them.
    kept = greedy_in_order(w)
    assert len(kept) == 52
    a, index = normalised(w)
    order = [list(index).index(c) for c in kept]
    r = np.linalg.qr(a[:, order], mode="r")
    assert np.all(np.abs(np.diag(r)) > TOLERANCE)


def test_same_columns_on_two_sample_sets_and_as_zerog():
    first = greedy_in_order(observation_matrix(seed=1))
    second = greedy_in_order(observation_matrix(seed=2))
    assert first == second
    expected = json.loads(FIXTURE.read_text())
    names = [f"{NAMES[c % 13]}{c // 13 + 1}" for c in first]
    assert names == expected["independent"]
    assert sum(1 for c in first if c % 13 < 10) == 36
