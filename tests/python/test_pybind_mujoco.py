"""zerog's inverse dynamics against MuJoCo's `mj_inverse`, live, on the same arms as the
Pinocchio test: an independent implementation (MuJoCo's own URDF importer, its own spatial
algebra about the centres of mass, its own frame conventions) of the same physics.

MuJoCo's model is built from the very URDF, meshes stripped (dynamics need no geometry):
`<visual>`, `<collision>`, `<transmission>` and `<gazebo>` removed, and `<dynamics>` removed
so that MuJoCo adds no damping or friction loss of its own. Then on both sides the same
random armature (MuJoCo `dof_armature`, zerog `Ia`) and the same viscous friction (MuJoCo
joint `damping`, a passive force −b q̇ that `mj_inverse` adds back as +b q̇; zerog `fv`).
Coulomb friction has no equivalent in MuJoCo (its friction loss is a constraint), so
`fc = 0`. Off-chain joints (Panda's fingers, …), locked at 0 in zerog, are held at
q = q̇ = q̈ = 0 in MuJoCo, which makes their subtrees rigid exactly as zerog's lock does.
Constraints are disabled (no joint limits may act).

Tolerance: relative error 1e-9 (2-norm of the difference over the 2-norm of MuJoCo's
torque). Both are float64 recursions with O(n) operations per joint; MuJoCo also
diagonalises each link's inertia (principal axes) when it compiles, which costs a few ulps
of the inertia's norm. The measured worst case is 4e-15 (KR210), so 1e-9 has a wide margin
while any modelling disagreement (a frame, an inertia, the armature) shows at 1e-6 or worse
(the positive control below: 1 % of armature).
"""

import importlib.util
import sys
from pathlib import Path

import mujoco
import numpy as np
import pytest

import zerog
from zerog.mujoco import plant_urdf

REPO = Path(__file__).resolve().parents[2]
TOL = 1e-9
STATES = 40

_spec = importlib.util.spec_from_file_location("oracle", REPO / "tools/oracle/make_pinocchio_fixtures.py")
oracle = sys.modules.get("oracle") or importlib.util.module_from_spec(_spec)
if "oracle" not in sys.modules:
    sys.modules["oracle"] = oracle
    _spec.loader.exec_module(oracle)


def urdf_path(spec):
    if spec["source"] == "erd":
        return oracle.erd_robots_dir() / spec["path"]
    if spec["source"] == "fixture":
        return oracle.FIXTURES / spec["path"]
    return REPO / spec["path"]


@pytest.fixture(scope="module", params=[s["robot"] for s in oracle.ROBOTS])
def arm(request):
    spec = next(s for s in oracle.ROBOTS if s["robot"] == request.param)
    path = urdf_path(spec)
    # The chain the Pinocchio oracle uses: URDF root to the spec's tip.
    base = oracle.parse_urdf(path)["root"]
    model = zerog.Model.from_urdf(path, base=base, tip=spec["tip"])
    # The bench plant's URDF without a payload: geometry, <dynamics>, transmissions dropped.
    mj = mujoco.MjModel.from_xml_string(plant_urdf(Path(path).read_text()))
    mj.opt.disableflags |= mujoco.mjtDisableBit.mjDSBL_CONSTRAINT
    return spec, model, mj


def test_inverse_dynamics_matches_mj_inverse(arm):
    spec, model, mj = arm
    n = model.dof
    rng = np.random.default_rng(spec["seed"] + 2000)
    armature = rng.uniform(0.0, spec["armature_max"], n)
    viscous = rng.uniform(0.0, 0.1 * spec["tau_scale"], n)
    p = model.parameters.reshape(n, 13)
    p[:, 10], p[:, 11], p[:, 12] = armature, 0.0, viscous
    model.parameters = p
    model.gravity = mj.opt.gravity
    joints = [mj.joint(name) for name in model.joint_names]
    dofs = [int(j.dofadr[0]) for j in joints]
    qpos = [int(j.qposadr[0]) for j in joints]
    mj.dof_armature[:] = 0.0
    mj.dof_damping[:] = 0.0
    mj.dof_armature[dofs] = armature
    mj.dof_damping[dofs] = viscous
    data = mujoco.MjData(mj)

    limits = model.position_limits
    lo = np.where(np.isfinite(limits[:, 0]), limits[:, 0], -np.pi)
    hi = np.where(np.isfinite(limits[:, 1]), limits[:, 1], np.pi)
    q = rng.uniform(lo, hi, (STATES, n))
    qd = rng.uniform(-2.0, 2.0, (STATES, n))
    qdd = rng.uniform(-5.0, 5.0, (STATES, n))
    got = model.inverse_dynamics(q, qd, qdd)
    worst = 0.0
    for s in range(STATES):
        data.qpos[:] = 0.0
        data.qvel[:] = 0.0
        data.qacc[:] = 0.0
        data.qpos[qpos] = q[s]
        data.qvel[dofs] = qd[s]
        data.qacc[dofs] = qdd[s]
        mujoco.mj_inverse(mj, data)
        want = data.qfrc_inverse[dofs]
        e = np.linalg.norm(got[s] - want) / np.linalg.norm(want)
        worst = max(worst, e)
        assert e <= TOL, f"{spec['robot']} state {s}: relative error {e:.2e}\n zerog {got[s]}\n mujoco {want}"
    print(f"{spec['robot']}: worst relative error against mj_inverse {worst:.1e}")


def test_the_mujoco_oracle_sees_a_wrong_armature(arm):
    """Positive control: the comparison fails when one side's armature is off by 1 %."""
    spec, model, mj = arm
    n = model.dof
    p = model.parameters.reshape(n, 13)
    p[:, 10], p[:, 11], p[:, 12] = 1.0, 0.0, 0.0
    m = model.copy()
    m.parameters = p
    m.gravity = mj.opt.gravity
    joints = [mj.joint(name) for name in m.joint_names]
    dofs = [int(j.dofadr[0]) for j in joints]
    mj.dof_armature[:] = 0.0
    mj.dof_damping[:] = 0.0
    mj.dof_armature[dofs] = 1.01
    data = mujoco.MjData(mj)
    qdd = np.full(n, 3.0)
    data.qacc[dofs] = qdd
    mujoco.mj_inverse(mj, data)
    want = data.qfrc_inverse[dofs]
    got = m.inverse_dynamics(np.zeros(n), np.zeros(n), qdd)
    # 1000 times the tolerance: the comparison cannot pass such an error.
    assert np.linalg.norm(got - want) / np.linalg.norm(want) > 1e3 * TOL
