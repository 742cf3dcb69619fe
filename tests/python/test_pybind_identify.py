"""The identification pipeline from Python: experiments, least squares, physically
consistent estimates, validation and excitation design, on exact data from zerog's own
inverse dynamics (so every estimate must reproduce the torques to rounding), and the errors
bad input gets."""

import math

import numpy as np
import pytest

import zerog

# Exact data: the relative residual is rounding only. 1e-9 leaves room for the conditioning
# of the base regressor (cond ~1e3 on these trajectories) times float64 rounding.
EXACT = 1e-9


@pytest.fixture(scope="module")
def model():
    return zerog.Model.default_robot()


def exact_experiment(model, design, samples=1500):
    """Samples of ``design``'s trajectory over one period, torques from eq. (1)."""
    t = np.linspace(0.0, design.period, samples, endpoint=False)
    q, qd, qdd = design.reference().sample(t)
    tau = model.inverse_dynamics(q, qd, qdd)
    return zerog.Experiment(t, q, tau, qd=qd, qdd=qdd)


@pytest.fixture(scope="module")
def designs(model):
    optimised = zerog.design_excitation(model, max_iterations=5, seed=3)
    held_out = zerog.design_excitation(model, max_iterations=0, seed=4)
    return optimised, held_out


@pytest.fixture(scope="module")
def identified(model, designs):
    p = model.parameters.reshape(6, 13)
    p[:, 10:] = [[5.0, 40.0, 20.0]] * 6  # armature, Coulomb and viscous friction to find
    truth = model.copy()
    truth.parameters = p.ravel()
    experiment = exact_experiment(truth, designs[0])
    return truth, zerog.identify(model, experiment), exact_experiment(truth, designs[1])


def test_excitation_design_lowers_the_condition_number_within_the_limits(designs):
    optimised, held_out = designs
    assert optimised.condition < optimised.start_condition[0]
    assert optimised.fine_grid_violation <= 0.0
    assert list(held_out.history["iteration"]) == [0]  # no iterations: the random feasible start
    assert held_out.condition == held_out.start_condition[0]
    # The boundary conditions of eq. (15)-(17): the paper's limits start at rest at q = 0.
    q, qd, qdd = optimised.reference().sample(0.0)
    np.testing.assert_allclose(q, 0.0, atol=1e-12)
    np.testing.assert_allclose(qd, 0.0, atol=1e-12)
    np.testing.assert_allclose(qdd, 0.0, atol=1e-12)
    assert optimised.a.shape == (6, 5) and optimised.b.shape == (6, 5)
    assert math.isclose(optimised.period, 2 * math.pi / 0.5)
    assert "ExcitationDesign(" in repr(optimised)


def test_the_reference_is_the_designed_fourier_series(designs):
    d = designs[0]
    t = np.linspace(0.0, d.period, 50)
    w = d.fundamental * np.arange(1, d.a.shape[1] + 1)
    q = d.offset + (np.sin(np.outer(t, w)) / w) @ d.a.T - (np.cos(np.outer(t, w)) / w) @ d.b.T
    np.testing.assert_allclose(d.reference().sample(t)[0], q, atol=1e-12)


def test_least_squares_reproduces_exact_torques(identified):
    truth, ident, held_out = identified
    assert ident.rank == 52  # of the KR210's 78 standard parameters (13 per link, drive terms included)
    assert ident.ols.relative_residual < EXACT
    assert ident.validate(held_out, "ols").global_relative < EXACT
    assert len(ident.expressions) == ident.rank
    assert ident.ols.values.shape == (ident.rank,)
    assert ident.ols.full_vector.shape == (78,)
    assert ident.parameter_names[:3] == ["m1", "mx1", "my1"]
    assert "Identification(" in repr(ident) and "Estimate(ols" in repr(ident.ols)


def test_the_least_squares_model_predicts_like_the_truth(identified):
    truth, ident, held_out = identified
    estimated = ident.model("ols")
    rng = np.random.default_rng(0)
    q, qd, qdd = (rng.uniform(-1, 1, (20, 6)) for _ in range(3))
    expected = truth.inverse_dynamics(q, qd, qdd)
    got = estimated.inverse_dynamics(q, qd, qdd)
    assert np.linalg.norm(got - expected) / np.linalg.norm(expected) < EXACT


def test_the_consistent_estimate_is_a_usable_model(identified, model):
    truth, ident, held_out = identified
    c = ident.consistent(model)
    assert isinstance(c.model, zerog.Model)
    assert np.all(c.smallest_pseudo_inertia_eigenvalue >= 0)
    # The truth is consistent, so the constrained fit can reach it: the interior-point
    # solver stops at a relative duality gap of 1e-10 of ‖τ‖², a residual of about 1e-5.
    assert c.relative_residual < 1e-4
    assert ident.validate(held_out, c.model).global_relative < 1e-4
    report = zerog.physical_consistency(c.model, 200)
    assert report["consistent"]
    assert report["pseudo_inertia_eigenvalues"].shape == (6, 4)


def test_predict_gives_measured_and_predicted_torques_per_joint(identified):
    truth, ident, held_out = identified
    pairs = ident.predict(held_out, "ols")
    assert len(pairs) == 6
    for measured, predicted in pairs:
        assert measured.shape == predicted.shape
        np.testing.assert_allclose(predicted, measured, atol=1e-7 * np.abs(measured).max())


def test_experiment_arrays_round_trip():
    t = np.arange(10) * 0.01
    q = np.arange(20.0).reshape(10, 2)
    e = zerog.Experiment(t, q, tau=2 * q)
    assert len(e) == 10 and e.dof == 2
    np.testing.assert_array_equal(e.q, q)
    np.testing.assert_array_equal(e.tau, 2 * q)
    assert e.qd is None
    assert len(e.slice(2, 7)) == 5
    assert repr(e) == "Experiment(10 samples of 2 joints over 0.090 s, q, tau)"


@pytest.mark.parametrize(
    "build, error, words",
    [
        (lambda: zerog.Experiment(np.arange(3.0), np.zeros((4, 2))), ValueError, "q: expected shape (3, dof)"),
        (lambda: zerog.Experiment(np.arange(3.0), np.zeros((3, 2)), tau=np.zeros((3, 3))), ValueError, "tau: expected shape (3, 2)"),
        (lambda: zerog.Experiment(np.array([0.0, 2.0, 1.0]), np.zeros((3, 1))), zerog.IdentifyError, "time"),
        (lambda: zerog.Experiment(np.arange(3.0), np.array([[0.0], [np.nan], [0.0]])), zerog.IdentifyError, "q"),
        (lambda: zerog.Experiment(np.zeros((3, 1)), np.zeros((3, 1))), ValueError, "time: expected shape (T,)"),
        (lambda: zerog.Experiment.from_record("/nonexistent/run.mcap"), FileNotFoundError, "run.mcap"),
        (lambda: zerog.Experiment(np.arange(3.0), "q"), TypeError, "q"),
    ],
)
def test_bad_experiments_are_refused_with_a_message(build, error, words):
    with pytest.raises(error, match=None) as info:
        build()
    assert words in str(info.value)


def test_bad_identification_input_is_refused(model, identified):
    truth, ident, held_out = identified
    short = zerog.Experiment(np.arange(3.0), np.zeros((3, 2)), tau=np.zeros((3, 2)))
    with pytest.raises(ValueError, match="experiment: 2 joints, expected 6"):
        zerog.identify(model, short)
    with pytest.raises(ValueError, match="parameters: expected 'ols', 'wls'"):
        ident.validate(held_out, "best")
    with pytest.raises(ValueError, match=r"parameters: expected shape \(78,\)"):
        ident.validate(held_out, np.zeros(3))
    no_torque = zerog.Experiment(np.arange(100) * 0.01, np.zeros((100, 6)))
    with pytest.raises(zerog.IdentifyError, match="without torques"):
        zerog.identify(model, no_torque)


@pytest.mark.parametrize(
    "limits, words",
    [
        ("moon", "limits: expected 'paper', 'model' or a dict"),
        ({"position": np.zeros((6, 2))}, "limits: missing key 'velocity'"),
        ({"position": np.zeros((6, 2)), "velocity": np.ones(6), "acceleration": np.ones(6), "jerk": 1}, "unknown key 'jerk'"),
        ({"position": np.zeros((5, 2)), "velocity": np.ones(6), "acceleration": np.ones(6)}, "expected shape (6, 2)"),
    ],
)
def test_bad_excitation_limits_are_refused(model, limits, words):
    with pytest.raises(ValueError) as info:
        zerog.design_excitation(model, limits=limits, max_iterations=0)
    assert words in str(info.value)


def test_infeasible_excitation_options_name_the_option(model):
    with pytest.raises(zerog.IdentifyError, match="harmonics"):
        zerog.design_excitation(model, harmonics=1)
    with pytest.raises(ValueError, match="objective"):
        zerog.design_excitation(model, objective="best")


@pytest.mark.parametrize(
    "call, words",
    [
        (lambda m, e: zerog.identify(m, e, border=-1), "border: expected an integer >= 0, got -1"),
        (lambda m, e: zerog.identify(m, e, position_filter=(-4, 5.0)), "position_filter order"),
        (lambda m, e: zerog.design_excitation(m, max_iterations=-1), "max_iterations: expected an integer >= 0"),
        (lambda m, e: zerog.design_excitation(m, seed=-3), "seed: expected an integer >= 0"),
        (lambda m, e: zerog.physical_consistency(m, -10), "configurations: expected an integer >= 0"),
        (lambda m, e: e.slice(-1, 3), "start: expected an integer >= 0"),
    ],
)
def test_negative_counts_are_value_errors(model, call, words):
    experiment = zerog.Experiment(np.arange(10) * 0.01, np.zeros((10, 6)), tau=np.zeros((10, 6)))
    with pytest.raises(ValueError) as info:
        call(model, experiment)
    assert words in str(info.value)
