"""zerog's Python Model against Pinocchio (pin 4.1), live: RNEA, gravity, mass matrix,
Coriolis matrix, forward dynamics and the regressor on every serial arm of
example-robot-data, the KR210 and the synthetic test chain, at random states, through the
batched calls (and the single-state calls, which must give the same numbers).

The Pinocchio side is built exactly as for the Rust fixture tests, by the fixture
generator's own `build` (tools/oracle/make_pinocchio_fixtures.py): the chain from the URDF
root to the tip, off-chain joints locked at 0 (buildReducedModel), continuous joints as
(cos, sin), Pinocchio's parameter order permuted to zerog's.

Tolerance: relative error (2-norm of the difference over the 2-norm of Pinocchio's value)
of 1e-9. Both libraries evaluate the same recursions in float64 in different orders; the
round-off of a 6- or 7-link recursion is a few hundred ulps (~1e-13) and forward dynamics
adds the condition number of M (at most ~1e3 on these arms), so 1e-9 leaves margin while a
modelling error (a wrong frame, armature or parameter) shows as 1e-4 or worse. Measured
worst cases on these arms: 3e-15 (RNEA), 2e-15 (forward dynamics), 8e-15 (Coriolis).
"""

import importlib.util
import math
import sys
from pathlib import Path

import numpy as np
import pinocchio as pin
import pytest

import zerog

REPO = Path(__file__).resolve().parents[2]
TOL = 1e-9
STATES = 40

_spec = importlib.util.spec_from_file_location("oracle", REPO / "tools/oracle/make_pinocchio_fixtures.py")
oracle = importlib.util.module_from_spec(_spec)
sys.modules["oracle"] = oracle
_spec.loader.exec_module(oracle)

#: zerog's inertial parameter k is Pinocchio's TO_PINOCCHIO[k] (Ixz and Iyy swap).
TO_PINOCCHIO = [0, 1, 2, 3, 4, 5, 7, 6, 8, 9]


def urdf_path(spec):
    if spec["source"] == "erd":
        return oracle.erd_robots_dir() / spec["path"]
    if spec["source"] == "fixture":
        return oracle.FIXTURES / spec["path"]
    return REPO / spec["path"]


def rel_err(got, want):
    return np.linalg.norm(np.asarray(got) - np.asarray(want)) / max(np.linalg.norm(want), 1e-300)


class Pair:
    """The same arm in zerog and Pinocchio, with the same random armature, and random states."""

    def __init__(self, spec):
        path = urdf_path(spec)
        self.name = spec["robot"]
        self.pin, base, tip, _locked, names, self.continuous = oracle.build(spec, path)
        self.zerog = zerog.Model.from_urdf(path, base=base, tip=tip)
        assert self.zerog.joint_names == names
        n = self.zerog.dof
        rng = np.random.default_rng(spec["seed"] + 1000)
        self.armature = rng.uniform(0.0, spec["armature_max"], n)
        self.pin.armature = self.armature.copy()
        self.data = self.pin.createData()
        p = self.zerog.parameters.reshape(n, 13)
        p[:, 10] = self.armature
        self.zerog.parameters = p
        self.zerog.gravity = self.pin.gravity.linear
        q_rng, qd_max = oracle.sample_bounds(self.pin, self.continuous)
        lo, hi = np.array(q_rng).T
        self.theta = rng.uniform(lo, hi, (STATES, n))
        self.qd = rng.uniform(-np.array(qd_max), qd_max, (STATES, n))
        self.qdd = rng.uniform(-5.0, 5.0, (STATES, n))
        self.tau = rng.uniform(-1.0, 1.0, (STATES, n)) * spec["tau_scale"]

    def q_pin(self, s):
        return oracle.theta_to_pin(self.pin, self.continuous, self.theta[s])

    def compare(self, what, got, want_of_state):
        worst = 0.0
        for s in range(STATES):
            e = rel_err(got[s], want_of_state(s))
            worst = max(worst, e)
            assert e <= TOL, f"{self.name} {what} state {s}: relative error {e:.2e} > {TOL:g}"
        return worst


@pytest.fixture(scope="module", params=[s["robot"] for s in oracle.ROBOTS])
def pair(request):
    spec = next(s for s in oracle.ROBOTS if s["robot"] == request.param)
    return Pair(spec)


def test_parameters_are_pinocchios_permuted(pair):
    p = pair.zerog.parameters.reshape(pair.zerog.dof, 13)
    for b in range(pair.zerog.dof):
        want = pair.pin.inertias[b + 1].toDynamicParameters()
        np.testing.assert_allclose(p[b, :10], want[TO_PINOCCHIO], rtol=1e-12, atol=1e-12)
    np.testing.assert_array_equal(p[:, 10], pair.armature)


def test_rnea(pair):
    got = pair.zerog.rnea(pair.theta, pair.qd, pair.qdd)
    pair.compare("rnea", got, lambda s: pin.rnea(pair.pin, pair.data, pair.q_pin(s), pair.qd[s], pair.qdd[s]))


def test_gravity_torque(pair):
    got = pair.zerog.gravity_torque(pair.theta)
    pair.compare("gravity", got, lambda s: pin.computeGeneralizedGravity(pair.pin, pair.data, pair.q_pin(s)))


def test_mass_matrix(pair):
    got = pair.zerog.mass_matrix(pair.theta)
    assert got.shape == (STATES, pair.zerog.dof, pair.zerog.dof)
    pair.compare("mass matrix", got, lambda s: pin.crba(pair.pin, pair.data, pair.q_pin(s)))


def test_coriolis_matrix(pair):
    got = pair.zerog.coriolis_matrix(pair.theta, pair.qd)
    pair.compare(
        "coriolis", got, lambda s: pin.computeCoriolisMatrix(pair.pin, pair.data, pair.q_pin(s), pair.qd[s])
    )


def test_forward_dynamics(pair):
    got = pair.zerog.forward_dynamics(pair.theta, pair.qd, pair.tau)
    pair.compare("forward dynamics", got, lambda s: pin.aba(pair.pin, pair.data, pair.q_pin(s), pair.qd[s], pair.tau[s]))


def test_regressor(pair):
    n = pair.zerog.dof
    got = pair.zerog.regressor(pair.theta, pair.qd, pair.qdd)
    assert got.shape == (STATES, n, 13 * n)
    inertial = [13 * b + k for b in range(n) for k in range(10)]
    pin_columns = [10 * b + TO_PINOCCHIO[k] for b in range(n) for k in range(10)]

    def want(s):
        y = pin.computeJointTorqueRegressor(pair.pin, pair.data, pair.q_pin(s), pair.qd[s], pair.qdd[s])
        return y[:, pin_columns]

    pair.compare("regressor", got[:, :, inertial], want)
    # The drive columns: armature q̈, Coulomb sign(q̇), viscous q̇ on the diagonal.
    for k, column in ((10, pair.qdd), (11, np.sign(pair.qd)), (12, pair.qd)):
        drive = got[:, :, [13 * b + k for b in range(n)]]
        np.testing.assert_array_equal(drive, np.einsum("ij,jk->ijk", column, np.eye(n)))


def test_single_state_calls_match_the_batch_exactly(pair):
    m = pair.zerog
    batch = {
        "rnea": m.rnea(pair.theta, pair.qd, pair.qdd),
        "mass_matrix": m.mass_matrix(pair.theta),
        "regressor": m.regressor(pair.theta, pair.qd, pair.qdd),
    }
    for s in (0, STATES - 1):
        np.testing.assert_array_equal(m.rnea(pair.theta[s], pair.qd[s], pair.qdd[s]), batch["rnea"][s])
        np.testing.assert_array_equal(m.mass_matrix(pair.theta[s]), batch["mass_matrix"][s])
        out = np.empty((m.dof, 13 * m.dof))
        assert m.regressor(pair.theta[s], pair.qd[s], pair.qdd[s], out=out) is out
        np.testing.assert_array_equal(out, batch["regressor"][s])


def test_regressor_times_parameters_is_inverse_dynamics(pair):
    m = pair.zerog.copy()
    n = m.dof
    p = m.parameters.reshape(n, 13)
    p[:, 11] = np.linspace(0.5, 2.0, n)  # Coulomb friction
    p[:, 12] = np.linspace(0.1, 0.3, n)  # viscous friction
    m.parameters = p
    y = m.regressor(pair.theta, pair.qd, pair.qdd)
    tau = m.inverse_dynamics(pair.theta, pair.qd, pair.qdd)
    for s in range(STATES):
        assert rel_err(y[s] @ m.parameters, tau[s]) <= TOL
    # The friction is what inverse_dynamics adds to rnea.
    np.testing.assert_allclose(
        tau - m.rnea(pair.theta, pair.qd, pair.qdd),
        p[:, 11] * np.sign(pair.qd) + p[:, 12] * pair.qd,
        rtol=1e-9,
        atol=1e-9 * np.abs(tau).max(),
    )


def test_continuous_joints_take_the_angle(pair):
    # One coordinate per joint whatever its type: Pinocchio's (cos, sin) pair is an angle here.
    types = pair.zerog.joint_types
    assert [t == "continuous" for t in types] == list(pair.continuous)
    if any(pair.continuous):
        limits = pair.zerog.position_limits
        for j, c in enumerate(pair.continuous):
            if c:
                assert limits[j, 0] == -math.inf and limits[j, 1] == math.inf
