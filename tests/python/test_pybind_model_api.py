"""The Python Model API as users meet it: loading, names, limits, gravity and parameters,
shapes of one state and of batches, `out=`, and the errors bad input gives (typed, naming the
argument and the expected shape; never an abort)."""

import copy
import math

import numpy as np
import pytest

import zerog

KR210 = zerog.Model.default_robot()
N = KR210.dof
RNG = np.random.default_rng(1)
Q, QD, QDD = (RNG.uniform(-1, 1, N) for _ in range(3))

TWO_LINK = """<robot name="two_link">
  <link name="base"/>
  <link name="l1"><inertial><mass value="2"/><origin xyz="0.5 0 0"/>
    <inertia ixx="0.01" iyy="0.2" izz="0.2" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="l2"><inertial><mass value="1"/><origin xyz="0.4 0 0"/>
    <inertia ixx="0.01" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="j1" type="revolute"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/>
    <limit lower="-2" upper="2" velocity="3" effort="50"/></joint>
  <joint name="j2" type="continuous"><parent link="l1"/><child link="l2"/>
    <origin xyz="1 0 0"/><axis xyz="0 0 1"/></joint>
</robot>"""


def test_default_robot_names_and_limits():
    m = zerog.Model.default_robot()
    assert m.dof == 6
    assert len(m.joint_names) == 6 and len(m.link_names) == 6
    assert m.joint_types == ["revolute"] * 6
    assert m.position_limits.shape == (6, 2)
    assert (m.position_limits[:, 0] < m.position_limits[:, 1]).all()
    assert m.velocity_limits.shape == (6,) and m.effort_limits.shape == (6,)
    np.testing.assert_array_equal(m.gravity, [0.0, 0.0, -9.81])
    assert len(m.urdf_sha256) == 64
    assert "dof=6" in repr(m)
    assert len(m.parameter_names) == 78 and m.parameter_names[:2] == ["m_1", "mx_1"]
    assert m.parameter_names[-1] == "fv_6" and zerog.PARAMETER_NAMES[10] == "Ia"


def test_from_urdf_string_picks_the_chain_and_reads_limits():
    m = zerog.Model.from_urdf_string(TWO_LINK)
    assert (m.dof, m.base, m.tip) == (2, "base", "l2")
    assert m.joint_types == ["revolute", "continuous"]
    np.testing.assert_array_equal(m.position_limits, [[-2, 2], [-math.inf, math.inf]])
    np.testing.assert_array_equal(m.velocity_limits, [3, math.inf])
    np.testing.assert_array_equal(m.effort_limits, [50, math.inf])
    # The planar two-link arm's mass matrix at q2 = 0, by hand: with I_i = Izz_com + m_i c_i^2
    # about joint i, M11 = I1 + I2 + m2 (l1^2 + 2 l1 c2) and M22 = I2.
    M = m.mass_matrix([0.0, 0.0])
    m1, c1, m2, c2, l1 = 2.0, 0.5, 1.0, 0.4, 1.0
    i1, i2 = 0.2 + m1 * c1**2, 0.1 + m2 * c2**2
    assert M[0, 0] == pytest.approx(i1 + i2 + m2 * (l1**2 + 2 * l1 * c2), rel=1e-14)
    assert M[1, 1] == pytest.approx(i2, rel=1e-14)


def test_from_urdf_file_and_chain_selection(tmp_path):
    path = tmp_path / "two_link.urdf"
    path.write_text(TWO_LINK)
    m = zerog.Model.from_urdf(path, tip="l1")
    assert m.dof == 1 and m.joint_names == ["j1"]
    assert zerog.Model.from_urdf(str(path), base="l1").joint_names == ["j2"]
    with pytest.raises(FileNotFoundError, match="cannot read URDF file"):
        zerog.Model.from_urdf(tmp_path / "missing.urdf")
    with pytest.raises(zerog.UrdfError, match='tip link "nowhere" is not in the URDF'):
        zerog.Model.from_urdf(path, tip="nowhere")
    with pytest.raises(zerog.UrdfError, match="not a URDF document"):
        zerog.Model.from_urdf_string("<html/>")
    with pytest.raises(TypeError):
        zerog.Model.from_urdf(42)


def test_one_state_and_batch_shapes():
    T = 5
    qs = RNG.uniform(-1, 1, (T, N))
    assert KR210.rnea(Q, QD, QDD).shape == (N,)
    assert KR210.rnea(qs, qs, qs).shape == (T, N)
    assert KR210.mass_matrix(qs).shape == (T, N, N)
    assert KR210.coriolis_matrix(Q, QD).shape == (N, N)
    assert KR210.regressor(qs, qs, qs).shape == (T, N, 13 * N)
    assert isinstance(KR210.kinetic_energy(Q, QD), float)
    assert KR210.potential_energy(qs).shape == (T,)
    assert KR210.rnea(np.empty((0, N)), np.empty((0, N)), np.empty((0, N))).shape == (0, N)


def test_out_is_filled_and_returned():
    out = np.full(N, np.nan)
    assert KR210.rnea(Q, QD, QDD, out=out) is out
    np.testing.assert_array_equal(out, KR210.rnea(Q, QD, QDD))
    # An out that is also an input is read before it is written.
    q = Q.copy()
    KR210.gravity_torque(q, out=q)
    np.testing.assert_array_equal(q, KR210.gravity_torque(Q))
    batch = np.empty((3, N, N))
    assert KR210.mass_matrix(np.tile(Q, (3, 1)), out=batch) is batch
    np.testing.assert_array_equal(batch[2], KR210.mass_matrix(Q))


def test_other_real_dtypes_and_lists_are_converted():
    want = KR210.rnea(Q, QD, QDD)
    np.testing.assert_array_equal(KR210.rnea(list(Q), tuple(QD), QDD), want)
    np.testing.assert_array_equal(KR210.gravity_torque(np.zeros(N, np.int32)), KR210.gravity_torque(np.zeros(N)))
    strided = np.zeros((N, 2))[:, 0]
    np.testing.assert_array_equal(KR210.gravity_torque(strided), KR210.gravity_torque(np.zeros(N)))
    fortran = np.asfortranarray(np.tile(Q, (4, 1)))
    np.testing.assert_array_equal(KR210.gravity_torque(fortran)[3], KR210.gravity_torque(Q))


@pytest.mark.parametrize(
    "call, error, message",
    [
        (lambda: KR210.rnea(Q[:5], QD, QDD), ValueError, r"q: expected shape \(6,\) or \(T, 6\), got \(5,\)"),
        (lambda: KR210.rnea(Q, QD[:5], QDD), ValueError, r"qd: expected shape \(6,\) like q, got \(5,\)"),
        (lambda: KR210.rnea(np.zeros((2, 6)), np.zeros((3, 6)), np.zeros((2, 6))), ValueError, r"qd: expected shape \(2, 6\) like q, got \(3, 6\)"),
        (lambda: KR210.rnea(np.zeros((2, 3, 6)), QD, QDD), ValueError, r"q: expected shape \(6,\) or \(T, 6\)"),
        (lambda: KR210.rnea(Q.astype(complex), QD, QDD), TypeError, "q: expected an array of real numbers .* complex"),
        (lambda: KR210.rnea(Q, ["a"] * 6, QDD), TypeError, "qd: expected an array of real numbers"),
        (lambda: KR210.rnea(Q, QD, np.ones(6, bool)), TypeError, "qdd: expected an array of real numbers"),
        (lambda: KR210.rnea(Q, QD, None), TypeError, "qdd: expected an array of real numbers"),
        (lambda: KR210.rnea(np.r_[Q[:5], np.nan], QD, QDD), ValueError, r"q\[5\] is NaN: expected finite values"),
        (lambda: KR210.gravity_torque(np.full((2, 6), np.inf)), ValueError, r"q\[0, 0\] is inf"),
        (lambda: KR210.rnea(Q, QD, QDD, out=np.zeros(5)), ValueError, r"out: expected shape \(6,\), got \(5,\)"),
        (lambda: KR210.rnea(Q, QD, QDD, out=np.zeros(6, np.float32)), TypeError, "out: expected a float64 numpy array"),
        (lambda: KR210.rnea(Q, QD, QDD, out=[0.0] * 6), TypeError, "out: expected a float64 numpy array"),
        (lambda: KR210.mass_matrix(Q, out=np.zeros((6, 6)).T[::1, ::2]), ValueError, "out: expected shape"),
        (lambda: KR210.mass_matrix(Q, out=np.asfortranarray(np.zeros((6, 6)))), ValueError, "C-contiguous"),
    ],
)
def test_bad_input_raises_a_typed_error_naming_the_argument(call, error, message):
    with pytest.raises(error, match=message):
        call()


def test_read_only_out_is_refused():
    out = np.zeros(N)
    out.flags.writeable = False
    with pytest.raises(ValueError, match="out: the array is read-only"):
        KR210.rnea(Q, QD, QDD, out=out)


def test_gravity_and_parameters_are_settable_and_checked():
    m = KR210.copy()
    m.gravity = [0, 0, 0]
    np.testing.assert_array_equal(m.gravity_torque(Q), np.zeros(N))
    assert KR210.gravity[2] == -9.81, "a copy is independent"
    np.testing.assert_array_equal(KR210.without_gravity().gravity, [0, 0, 0])
    with pytest.raises(ValueError, match=r"gravity: expected shape \(3,\)"):
        m.gravity = [0, 0]
    with pytest.raises(ValueError, match=r"gravity\[2\] is NaN"):
        m.gravity = [0, 0, math.nan]
    p = m.parameters
    assert p.shape == (13 * N,)
    p2 = p.reshape(N, 13).copy()
    p2[0, 0] *= 2  # link 1's mass
    m.parameters = p2
    assert m.parameters[0] == 2 * p[0]
    with pytest.raises(ValueError, match=r"parameters: expected shape \(78,\) or \(6, 13\)"):
        m.parameters = p[:-1]
    bad = p.copy()
    bad[0] = -1.0
    with pytest.raises(zerog.ModelError, match="mass must be >= 0"):
        m.parameters = bad
    assert m.parameters[0] == 2 * p[0], "a refused parameter vector leaves the model as it was"
    deep = copy.deepcopy(m)
    deep.gravity = [1, 2, 3]
    assert m.gravity[0] == 0


def test_forward_dynamics_inverts_inverse_dynamics_and_names_a_failing_state():
    tau = KR210.rnea(Q, QD, QDD)
    np.testing.assert_allclose(KR210.forward_dynamics(Q, QD, tau), QDD, rtol=1e-9, atol=1e-9)
    m = KR210.copy()
    p = m.parameters.reshape(N, 13)
    p[:, :10] = 0.0  # massless links and no armature: M = 0
    p[:, 10] = 0.0
    m.parameters = p
    with pytest.raises(zerog.DynamicsError, match="forward_dynamics, state 0: the mass matrix is not positive definite"):
        m.forward_dynamics(np.zeros((3, N)), np.zeros((3, N)), np.zeros((3, N)))
    with pytest.raises(zerog.DynamicsError, match="^forward_dynamics: the mass matrix"):
        m.forward_dynamics(Q, QD, tau)


def test_errors_are_value_errors_and_exported():
    for e in (zerog.UrdfError, zerog.ModelError, zerog.DynamicsError, zerog.RecordError, zerog.ConfigError):
        assert issubclass(e, ValueError) and e.__module__ == "zerog"
    assert issubclass(zerog.InternalError, RuntimeError)


SLIDER = """<robot name="slider">
  <link name="base"/>
  <link name="arm"><inertial><mass value="3"/><origin xyz="0.2 0 0"/>
    <inertia ixx="0.01" iyy="0.1" izz="0.1" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <link name="carriage"><inertial><mass value="2"/><origin xyz="0.1 0 0"/>
    <inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial></link>
  <joint name="shoulder" type="revolute"><parent link="base"/><child link="arm"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" velocity="3" effort="50"/></joint>
  <joint name="slide" type="prismatic"><parent link="arm"/><child link="carriage"/><axis xyz="1 0 0"/>
    <limit lower="-1" upper="1" velocity="1" effort="100"/></joint>
</robot>"""


@pytest.mark.parametrize(
    "call",
    [
        lambda m: m.rnea(Q, np.full(N, 1e200), QDD),
        lambda m: m.rnea(Q, QD, np.full(N, 1e308)),
        lambda m: m.inverse_dynamics(Q, np.full(N, 1e200), QDD),
        lambda m: m.coriolis_matrix(Q, np.full(N, 1e308)),  # C is linear in qd: 1e200 has an answer
        lambda m: m.forward_dynamics(Q, np.full(N, 1e200), np.zeros(N)),
        lambda m: m.forward_dynamics(Q, QD, np.full(N, 1e308)),
        lambda m: m.regressor(Q, np.full(N, 1e200), QDD),
        lambda m: m.regressor(Q, QD, np.full(N, 1e308)),
        lambda m: m.kinetic_energy(Q, np.full(N, 1e200)),
    ],
)
def test_finite_inputs_that_overflow_are_a_dynamics_error_not_nan(call):
    with pytest.raises(zerog.DynamicsError, match="the result is not finite although the inputs are"):
        call(KR210)


def test_overflow_in_a_batch_names_the_state_and_position_only_algorithms_check_too():
    qd = np.zeros((4, N))
    qd[2, 1] = 1e200
    with pytest.raises(zerog.DynamicsError, match=r"^rnea, state 2: the result is not finite"):
        KR210.rnea(np.zeros((4, N)), qd, np.zeros((4, N)))
    # A prismatic joint's position enters M, G and the potential energy squared or linearly.
    slider = zerog.Model.from_urdf_string(SLIDER)
    far = np.array([0.3, 1e200])
    with pytest.raises(zerog.DynamicsError, match="^mass_matrix: the result is not finite"):
        slider.mass_matrix(far)
    with pytest.raises(zerog.DynamicsError, match="^gravity_torque: the result is not finite"):
        slider.gravity_torque(np.array([0.3, 1e308]))
    with pytest.raises(zerog.DynamicsError, match="^potential_energy: the result is not finite"):
        slider.potential_energy(np.array([0.3, 1e308]))
    # Large but not overflowing is an answer.
    assert np.isfinite(KR210.rnea(Q, np.full(N, 1e100), QDD)).all()


def test_gravity_and_parameters_beyond_their_bounds_are_refused_and_change_nothing():
    m = KR210.copy()
    for g in ([0, 0, 1e308], [0, 0, -1001.0], [800.0, 800.0, 0.0]):
        with pytest.raises(zerog.ModelError, match=r"gravity: gravity of magnitude .* beyond the bound of 1e3 m/s²"):
            m.gravity = g
    np.testing.assert_array_equal(m.gravity, [0.0, 0.0, -9.81])
    m.gravity = [0.0, 0.0, -1000.0]  # the bound itself is allowed
    p = KR210.parameters
    for k, what in ((0, "the body mass"), (2, "the body's first moment of mass"), (6, "the body's inertia"), (12, "the drive's armature or friction")):
        bad = p.copy()
        bad[13 + k] = 1e300 if k != 2 else -1e300
        with pytest.raises(zerog.ModelError, match=rf"parameters: joint 1: {what} is -?1e300, beyond the bound of ±1e9"):
            m.parameters = bad
    np.testing.assert_array_equal(m.parameters, p)
    # The URDF loader's plausibility bound (1e6 kg) refuses it before the model's own.
    with pytest.raises(zerog.UrdfError, match="is 1e300 kg: expected a magnitude of at most 1e6 kg"):
        zerog.Model.from_urdf_string(TWO_LINK.replace('<mass value="2"/>', '<mass value="1e300"/>'))


def test_a_huge_batch_is_a_memory_error_with_the_size(tmp_path):
    # In a child with its address space capped, so that the 3.7 GB result cannot be had.
    import subprocess
    import sys

    code = """
import resource, numpy as np, zerog
resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
m = zerog.Model.default_robot()
q = np.zeros((1_000_000, 6))
try:
    m.regressor(q, q, q)
except MemoryError as e:
    print("MemoryError:", e)
"""
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert "MemoryError: regressor (a result of shape (1000000, 6, 78)): cannot allocate 3744000000 bytes" in out.stdout


def test_a_setter_works_while_another_thread_runs_a_batch_on_the_model():
    import threading

    m = KR210.copy()
    q = np.tile(Q, (20_000, 1))
    ground = KR210.gravity_torque(Q)
    space = np.zeros(N)
    errors, batches = [], []

    def run():
        try:
            for _ in range(20):
                batches.append(m.gravity_torque(q))
        except Exception as e:  # the assertion below names it
            errors.append(e)

    t = threading.Thread(target=run)
    t.start()
    sets = 0
    while t.is_alive():  # set it for as long as the batches run
        m.gravity = [0.0, 0.0, 0.0] if sets % 2 else [0.0, 0.0, -9.81]
        sets += 1
    t.join()
    assert sets > 20 and len(batches) == 20
    assert not errors, errors
    # Each batch saw one gravity from start to end: its copy of the model.
    for b in batches:
        assert np.allclose(b, ground, atol=1e-9) or np.allclose(b, space, atol=1e-9)


def test_a_setter_while_another_thread_holds_the_model_is_a_model_in_use_error():
    import threading

    m = KR210.copy()
    holding, release = threading.Event(), threading.Event()

    class SlowGains:
        """Converted while the controller's constructor holds the model."""

        def __array__(self, dtype=None, copy=None):
            holding.set()
            release.wait(10)
            return np.full(N, 100.0)

    built = []
    t = threading.Thread(target=lambda: built.append(zerog.PdPlus(m, zerog.Hold(Q), SlowGains(), 10.0)))
    t.start()
    assert holding.wait(10)
    with pytest.raises(zerog.ModelInUseError, match="Model.gravity: the model is in use by another thread"):
        m.gravity = [0.0, 0.0, 0.0]
    release.set()
    t.join()
    assert built and issubclass(zerog.ModelInUseError, RuntimeError)
    m.gravity = [0.0, 0.0, 0.0]  # free again
    # A call converting its argument does not hold the model: the conversion may set it.

    class SettingInput:
        def __array__(self, dtype=None, copy=None):
            m.gravity = [0.0, 0.0, -9.81]
            return np.asarray(Q)

    np.testing.assert_allclose(m.gravity_torque(SettingInput()), KR210.gravity_torque(Q), rtol=1e-12)
