"""The controllers and references from Python: each law's torque against its formula written
with the Model's own algorithms, ground and space mode, saturation, faults (latched, never an
exception), reset, and configuration errors. Tolerances: 1e-12 relative, the round-off of
the same float64 operations done in another order (numpy's sums against Rust's)."""

import math

import numpy as np
import pytest

import zerog

MODEL = zerog.Model.default_robot()
N = MODEL.dof
RNG = np.random.default_rng(11)
A = RNG.uniform(-0.3, 0.3, (N, 5))
B = RNG.uniform(-0.3, 0.3, (N, 5))
Q0 = np.array([0.1, -1.2, 1.0, 0.2, 0.5, -0.3])
FOURIER = zerog.FourierTrajectory(0.5, Q0, A, B)
KP = np.linspace(1e4, 2e3, N)
KD = np.linspace(800.0, 100.0, N)
#: No saturation where a test checks a law's formula (the default limit is the URDF's effort).
FREE = {"torque_limit": math.inf}


def close(a, b):
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-12 * np.abs(b).max())


def test_fourier_reference_derivatives_match_finite_differences():
    t = np.linspace(0.0, 12.0, 241)
    q, qd, qdd = FOURIER.sample(t)
    assert q.shape == (241, N)
    h = 1e-5
    qp, qdp, _ = FOURIER.sample(t + h)
    qm, qdm, _ = FOURIER.sample(t - h)
    np.testing.assert_allclose((qp - qm) / (2 * h), qd, atol=1e-8)
    np.testing.assert_allclose((qdp - qdm) / (2 * h), qdd, atol=1e-8)
    # Eq. (15)-(17): starting_at puts q(0) at the start, q̇(0) = Σ a, q̈(0) = w_f Σ l b.
    start = zerog.FourierTrajectory.starting_at(0.5, Q0, A, B)
    q0, qd0, qdd0 = start.sample(0.0)
    close(q0, Q0)
    close(qd0, A.sum(axis=1))
    close(qdd0, 0.5 * (B * np.arange(1, 6)).sum(axis=1))


def test_quintic_and_hold():
    goal = Q0 + 0.5
    move = zerog.QuinticMove(Q0, goal, 1.0, 2.0)
    q, qd, qdd = move.sample(np.array([0.0, 1.0, 2.0, 3.0, 4.0]))
    close(q[[0, 1]], np.tile(Q0, (2, 1)))
    close(q[[3, 4]], np.tile(goal, (2, 1)))
    close(q[2], (Q0 + goal) / 2)
    assert np.abs(qd[[1, 3]]).max() < 1e-12 and np.abs(qdd[[1, 3]]).max() < 1e-9
    q, qd, qdd = zerog.Hold(Q0).sample(5.0)
    close(q, Q0)
    assert not qd.any() and not qdd.any()
    assert "QuinticMove(dof=6" in repr(move)


def test_pd_plus_is_model_feedforward_plus_pd():
    c = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    q = Q0 + RNG.uniform(-0.01, 0.01, N)
    qd = RNG.uniform(-0.1, 0.1, N)
    for t in (0.0, 0.001, 0.002):
        tau = c.step(t, q, qd)
        qdes, qddes, qdddes = FOURIER.sample(t)
        want = MODEL.inverse_dynamics(qdes, qddes, qdddes) + KP * (qdes - q) + KD * (qddes - qd)
        close(tau, want)
        assert c.status.is_nominal and c.time == pytest.approx(t, abs=1e-15)
        close(c.desired[0], qdes)


def test_space_mode_drops_the_gravity_term():
    hold = zerog.Hold(Q0)
    ground = zerog.PdPlus(MODEL, hold, KP, KD, **FREE)
    space = zerog.PdPlus(MODEL, hold, KP, KD, mode="space", **FREE)
    z = np.zeros(N)
    close(ground.step(0.0, Q0, z), MODEL.gravity_torque(Q0))
    np.testing.assert_array_equal(space.step(0.0, Q0, z), z)
    assert space.mode == "space"


def test_variable_structure_adds_the_switching_term_with_sign_zero():
    ups = np.full(N, 50.0)
    hold = zerog.Hold(Q0)
    vs = zerog.VariableStructure(MODEL, hold, KP, KD, ups, **FREE)
    pd = zerog.PdPlus(MODEL, hold, KP, KD, **FREE)
    qd = np.array([0.1, -0.1, 0.0, 0.2, -0.2, 0.0])
    pd_torque = pd.step(0.0, Q0, qd)
    close(vs.step(0.0, Q0, qd) - pd_torque, ups * np.sign(-qd))  # ė = −q̇, sign(0) = 0
    layer = zerog.VariableStructure(MODEL, hold, KP, KD, ups, boundary_layer=0.4, **FREE)
    close(layer.step(0.0, Q0, qd) - pd_torque, ups * np.clip(-qd / 0.4, -1, 1))


def test_computed_torque_with_the_exact_model():
    c = zerog.ComputedTorque(MODEL, FOURIER, 900.0, 60.0, **FREE)
    q = Q0 + 0.01
    qd = np.full(N, 0.05)
    tau = c.step(0.0, q, qd)
    qdes, qddes, qdddes = FOURIER.sample(0.0)
    a = qdddes + 60.0 * (qddes - qd) + 900.0 * (qdes - q)
    close(tau, MODEL.rnea(q, qd, a) + MODEL.friction_torque(qddes))


def test_cascade_runs_and_its_first_derivative_is_zero():
    c = zerog.CascadedPdPlus(MODEL, zerog.Hold(Q0), 15.0, 0.0, KD, 0.1 * KD, derivative_filter_time=2e-3, **FREE)
    z = np.zeros(N)
    # At the reference and at rest, the first step is the feedforward alone.
    close(c.step(0.0, Q0, z), MODEL.gravity_torque(Q0))
    assert c.step(0.001, Q0 - 0.01, z).shape == (N,)


def test_saturation_faults_and_reset():
    c = zerog.PdPlus(MODEL, zerog.Hold(Q0), KP, KD, torque_limit=100.0)
    tau = c.step(0.0, Q0 + 0.5, np.zeros(N))
    assert np.abs(tau).max() <= 100.0 and any(c.status.saturated)
    assert "saturated" in repr(c.status)
    bad = Q0.copy()
    bad[2] = math.nan
    tau = c.step(0.001, bad, np.zeros(N))
    np.testing.assert_array_equal(tau, np.zeros(N))
    assert c.status.fault == {"kind": "NonFinitePosition", "joint": 2, "message": "measured position of joint 2 is not finite"}
    c.step(0.002, Q0, np.zeros(N))
    assert c.status.is_faulted, "faults latch"
    c.reset()
    c.step(5.0, Q0, np.zeros(N))
    assert not c.status.is_faulted and c.time == 5.0


def test_a_time_that_does_not_increase_is_a_fault():
    c = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    c.step(1.0, Q0, np.zeros(N))
    c.step(1.0, Q0, np.zeros(N))
    assert c.status.fault["kind"] == "NonPositivePeriod"


def test_step_into_and_step_period():
    c = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    d = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    out = np.empty(N)
    z = np.zeros(N)
    assert c.step_into(0.0, Q0, z, out) is out
    np.testing.assert_array_equal(out, d.step_period(1e-3, Q0, z))
    c.step_into(0.004, Q0, z, out)
    np.testing.assert_array_equal(out, d.step_period(0.004, Q0, z))
    with pytest.raises(TypeError, match="out: expected a float64"):
        c.step_into(0.005, Q0, z, np.empty(N, np.float32))


@pytest.mark.parametrize(
    "make, error, message",
    [
        (lambda: zerog.PdPlus(MODEL, FOURIER, KP[:3], KD), ValueError, r"kp: expected a number or shape \(6,\)"),
        (lambda: zerog.PdPlus(MODEL, FOURIER, -KP, KD), zerog.ConfigError, "must be >= 0"),
        (lambda: zerog.PdPlus(MODEL, FOURIER, KP, KD, mode="orbit"), ValueError, "mode: expected 'ground' or 'space'"),
        (lambda: zerog.PdPlus(MODEL, zerog.Hold([0.0, 0.0]), KP, KD), ValueError, "reference: expected 6 joints"),
        (lambda: zerog.PdPlus(MODEL, FOURIER, KP, KD, torque_limit=0.0), zerog.ConfigError, "torque limit"),
        (lambda: zerog.FourierTrajectory(-1.0, Q0, A, B), zerog.ConfigError, "fundamental"),
        (lambda: zerog.FourierTrajectory(1.0, Q0, A[:, :2], B), ValueError, "b: expected as many harmonics as a"),
        (lambda: zerog.FourierTrajectory(1.0, Q0, np.zeros((N, 11)), np.zeros((N, 11))), ValueError, "harmonics"),
        (lambda: zerog.QuinticMove(Q0, Q0, 0.0, 0.0), zerog.ConfigError, "duration"),
        (lambda: zerog.Hold([math.nan] * 3), zerog.ConfigError, "must be finite"),
    ],
)
def test_configuration_errors(make, error, message):
    with pytest.raises(error, match=message):
        make()


def test_wrong_measurement_shapes_raise():
    c = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    with pytest.raises(ValueError, match=r"qd: expected shape \(6,\), got \(5,\)"):
        c.step(0.0, Q0, np.zeros(5))


LIMIT = np.array([3e3, 5e3, 2e3, 100.0, 60.0, 20.0])
CONTROLLERS = {
    "pd_plus": lambda ref, **kw: zerog.PdPlus(MODEL, ref, KP, KD, **kw),
    "vs": lambda ref, **kw: zerog.VariableStructure(MODEL, ref, KP, KD, np.full(N, 50.0), **kw),
    "vs_layer": lambda ref, **kw: zerog.VariableStructure(MODEL, ref, KP, KD, np.full(N, 50.0), boundary_layer=0.4, **kw),
    "cascade": lambda ref, **kw: zerog.CascadedPdPlus(MODEL, ref, 15.0, 0.05, KD, 0.1 * KD, derivative_filter_time=2e-3, **kw),
    "computed_torque": lambda ref, **kw: zerog.ComputedTorque(MODEL, ref, 900.0, 60.0, **kw),
}


def measured(k):
    """A state near FOURIER at step k (1 ms steps): a few mrad and 0.1 rad/s off."""
    qdes, qddes, _ = FOURIER.sample(k * 1e-3)
    return qdes + 0.01 * np.sin(0.7 * k + np.arange(N)), qddes + 0.2 * np.cos(1.3 * k - np.arange(N))


@pytest.mark.parametrize("mode", ["ground", "space"])
@pytest.mark.parametrize("name", CONTROLLERS)
def test_last_parts_sum_to_the_unsaturated_torque_and_clip_to_the_command(name, mode):
    free = CONTROLLERS[name](FOURIER, mode=mode, **FREE)
    limited = CONTROLLERS[name](FOURIER, mode=mode, torque_limit=LIMIT)
    saturated = 0
    for k in range(30):
        q, qd = measured(k)
        tau = free.step(k * 1e-3, q, qd)
        command = limited.step(k * 1e-3, q, qd)
        parts = free.last_parts
        assert set(parts) == {"feedforward", "feedback", "switching"}
        total = parts["feedforward"] + parts["feedback"] + parts["switching"]
        if name == "computed_torque":
            # feedforward = torque − M̂(q)(K_P e + K_D ė), then the sum: two half-ulp roundings.
            scale = np.maximum(np.abs(tau), np.abs(parts["feedforward"]))
            assert (np.abs(total - tau) <= np.finfo(float).eps * scale).all()
        else:
            np.testing.assert_array_equal(total, tau)  # the law's own sum, bit for bit
        for key, value in limited.last_parts.items():
            np.testing.assert_array_equal(value, parts[key])  # saturation does not touch them
        np.testing.assert_array_equal(command, np.clip(tau, -LIMIT, LIMIT))
        np.testing.assert_allclose(command, np.clip(total, -LIMIT, LIMIT), rtol=0, atol=np.abs(total - tau).max())
        assert limited.status.saturated == list(np.abs(tau) > LIMIT)
        saturated += any(limited.status.saturated)
    assert saturated > 0, "nothing saturated: the clip is untested"


def test_last_parts_are_what_each_law_says():
    z = np.zeros(N)
    hold = zerog.Hold(Q0)
    # PD+ at the reference: in space mode nothing to feed forward or back; on the ground, gravity.
    space = zerog.PdPlus(MODEL, hold, KP, KD, mode="space", **FREE)
    space.step(0.0, Q0, z)
    for value in space.last_parts.values():
        np.testing.assert_array_equal(value, z)
    ground = zerog.PdPlus(MODEL, hold, KP, KD, **FREE)
    ground.step(0.0, Q0, z)
    close(ground.last_parts["feedforward"], MODEL.gravity_torque(Q0))
    np.testing.assert_array_equal(ground.last_parts["feedback"], z)
    # PD+ off a moving reference: inverse dynamics on the desired motion, K_P e + K_D ė.
    c = zerog.PdPlus(MODEL, FOURIER, KP, KD, **FREE)
    q, qd = measured(3)
    c.step(0.0, q, qd)
    qdes, qddes, qdddes = FOURIER.sample(0.0)
    close(c.last_parts["feedforward"], MODEL.inverse_dynamics(qdes, qddes, qdddes))
    close(c.last_parts["feedback"], KP * (qdes - q) + KD * (qddes - qd))
    # VS: the switching part is Υ sign(ė), sign(0) = 0; the rest is PD+'s.
    ups = np.full(N, 50.0)
    vs = zerog.VariableStructure(MODEL, hold, KP, KD, ups, **FREE)
    pd = zerog.PdPlus(MODEL, hold, KP, KD, **FREE)
    q, qd = Q0 + 0.01, np.array([0.1, -0.1, 0.0, 0.2, -0.2, 0.0])
    vs.step(0.0, q, qd)
    pd.step(0.0, q, qd)
    np.testing.assert_array_equal(vs.last_parts["switching"], ups * np.sign(-qd))
    np.testing.assert_array_equal(vs.last_parts["feedback"], pd.last_parts["feedback"])
    # Cascade, first step (the filtered derivative starts at 0): K_P* (q̇_d + K_p e + K_d ė − q̇).
    cascade = zerog.CascadedPdPlus(MODEL, hold, 15.0, 0.05, KD, 0.1 * KD, derivative_filter_time=2e-3, **FREE)
    cascade.step(0.0, q, qd)
    close(cascade.last_parts["feedback"], KD * (15.0 * (Q0 - q) + 0.05 * (0 - qd) - qd))
    close(cascade.last_parts["feedforward"], MODEL.gravity_torque(Q0))
    np.testing.assert_array_equal(cascade.last_parts["switching"], z)
    # Computed torque: M̂(q)(K_P e + K_D ė) and the model at the measured state.
    ct = zerog.ComputedTorque(MODEL, FOURIER, 900.0, 60.0, **FREE)
    q, qd = measured(5)
    ct.step(0.0, q, qd)
    close(ct.last_parts["feedback"], MODEL.mass_matrix(q) @ (60.0 * (qddes - qd) + 900.0 * (qdes - q)))
    close(ct.last_parts["feedforward"], MODEL.rnea(q, qd, qdddes) + MODEL.friction_torque(qddes))


def test_last_parts_are_nan_when_the_law_did_not_run():
    c = zerog.VariableStructure(MODEL, FOURIER, KP, KD, 50.0, **FREE)
    assert all(np.isnan(v).all() and v.shape == (N,) for v in c.last_parts.values()), "no step yet"
    c.step(0.0, Q0, np.zeros(N))
    assert not any(np.isnan(v).any() for v in c.last_parts.values())
    c.step(0.001, Q0, np.full(N, math.nan))
    assert all(np.isnan(v).all() for v in c.last_parts.values()), "faulted: the command is the fault torque"
    c.reset()
    assert all(np.isnan(v).all() for v in c.last_parts.values()), "reset: no step since"


def test_last_parts_go_into_a_record(tmp_path):
    c = zerog.VariableStructure(MODEL, FOURIER, KP, KD, 50.0, torque_limit=LIMIT)
    path = tmp_path / "run.mcap"
    with zerog.RecordWriter(path, zerog.RunMetadata.for_model(MODEL, controller="vs")) as w:
        for k in range(5):
            q, qd = measured(k)
            tau = c.step(k * 1e-3, q, qd)
            w.write_command(k * 1e-3, tau, **c.last_parts, saturated=c.status.saturated)
    command = zerog.read_record(path).command
    np.testing.assert_array_equal(command.switching[-1], c.last_parts["switching"])
    assert not np.isnan(command.feedforward).any() and command.saturated.any()


@pytest.mark.parametrize("name", CONTROLLERS)
@pytest.mark.parametrize(
    "refused",
    [
        lambda c, k: c.step(k * 1e-3, Q0, np.zeros(N - 1)),
        lambda c, k: c.step(k * 1e-3, "q", np.zeros(N)),
        lambda c, k: c.step(k * 1e-3, np.zeros((2, N)), np.zeros(N)),
        lambda c, k: c.step_period(1e-3, np.zeros(N + 1), np.zeros(N)),
        lambda c, k: c.step_into(k * 1e-3, Q0, np.zeros(N), np.zeros(N, dtype=np.float32)),
        lambda c, k: c.step_into(k * 1e-3, Q0, [1j] * N, np.zeros(N)),
    ],
)
def test_a_refused_step_leaves_the_controller_exactly_as_it_was(name, refused):
    seen, clean = CONTROLLERS[name](FOURIER), CONTROLLERS[name](FOURIER)
    for k in range(30):
        q, qd = measured(k)
        if k in (0, 7, 8, 20):  # first step, twice in a row, later
            with pytest.raises((ValueError, TypeError)):
                refused(seen, k)
        a, b = seen.step(k * 1e-3, q, qd), clean.step(k * 1e-3, q, qd)
        assert a.tobytes() == b.tobytes(), f"step {k}"
        assert seen.time == clean.time
        assert [d.tobytes() for d in seen.desired] == [d.tobytes() for d in clean.desired]
    # And the firmware's form.
    with pytest.raises(ValueError):
        seen.step_period(1e-3, np.zeros(N + 1), np.zeros(N))
    q, qd = measured(30)
    assert seen.step_period(1e-3, q, qd).tobytes() == clean.step_period(1e-3, q, qd).tobytes()
