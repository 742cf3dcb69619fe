"""identify and validate with several experiments, validation on every held-out sample
whatever the training options, and measured velocities used when given."""

import numpy as np
import pytest

import zerog


def _log(model, seed, samples=3000, rate=500.0, noise=0.0):
    rng = np.random.default_rng(seed)
    dof = model.dof
    trajectory = zerog.FourierTrajectory(
        1.5, rng.uniform(-0.4, 0.4, dof), rng.uniform(-0.4, 0.4, (dof, 5)), rng.uniform(-0.4, 0.4, (dof, 5))
    )
    t = np.arange(samples) / rate
    q, qd, qdd = trajectory.sample(t)
    tau = model.inverse_dynamics(q, qd, qdd) + noise * rng.standard_normal((samples, dof))
    return t, q, qd, qdd, tau


@pytest.fixture(scope="module")
def model():
    return zerog.Model.default_robot()


def test_a_list_of_experiments_identifies_from_all_of_them(model):
    logs = [_log(model, s) for s in (1, 2)]
    experiments = [zerog.Experiment(t, q, tau, qd, qdd) for t, q, qd, qdd, tau in logs]
    both = zerog.identify(model, experiments)
    one = zerog.identify(model, experiments[0])
    assert both.rows == 2 * one.rows == 2 * 6 * 3000
    # Exact data: both predict both files' torques to rounding.
    assert both.validate(experiments, "ols").global_relative < 1e-8
    # A tuple works too; an empty list and a non-experiment are named errors.
    assert zerog.identify(model, tuple(experiments)).rows == both.rows
    with pytest.raises(ValueError, match="at least one Experiment"):
        zerog.identify(model, [])
    with pytest.raises(TypeError, match=r"experiment\[1\]: expected an Experiment"):
        zerog.identify(model, [experiments[0], "file.csv"])


def test_filters_do_not_run_across_the_boundary_of_two_files(model):
    t, q, qd, qdd, tau = _log(model, 3, samples=4000)
    halves = [zerog.Experiment(t[s], q[s], tau[s]) for s in (slice(0, 2000), slice(2000, 4000))]
    options = dict(position_filter=(4, 20.0), border=25, decimation=5)
    split = zerog.identify(model, halves, **options)
    # Each half loses its own 1 + 25 samples at each end before decimation by 5.
    assert split.rows == 2 * 6 * -(-(2000 - 2 - 50) // 5)


def test_validation_does_not_move_with_the_training_options(model):
    train = _log(model, 4, noise=0.5)
    t, q, qd, qdd, tau = _log(model, 5, noise=0.5)
    held_out = zerog.Experiment(t, q, tau, qd, qdd)
    experiment = zerog.Experiment(train[0], train[1], train[4], train[2], train[3])
    plain = zerog.identify(model, experiment)
    thinned = zerog.identify(model, experiment, decimation=5, velocity_threshold=[0.3] * 6)
    x = plain.ols.full_vector
    # The same parameters, validated from two identifications with different processing:
    # the default validation (every sample) is the same, the processed one is not.
    a, b = plain.validate(held_out, x), thinned.validate(held_out, x)
    np.testing.assert_array_equal(a.joint_relative, b.joint_relative)
    processed = thinned.validate_processed(held_out, x)
    assert not np.array_equal(processed.joint_relative, a.joint_relative)
    assert plain.validate_processed(held_out, x).global_relative == pytest.approx(a.global_relative, rel=1e-12)


def test_measured_velocities_change_the_result_when_accelerations_are_not_given(model):
    t, q, qd, qdd, tau = _log(model, 6)
    # Quantised positions: differences of q are noisy, the measured qd is exact.
    q_coarse = np.round(q / 1e-4) * 1e-4
    without = zerog.identify(model, zerog.Experiment(t, q_coarse, tau), check_excitation=False)
    with_qd = zerog.identify(model, zerog.Experiment(t, q_coarse, tau, qd=qd), check_excitation=False)
    assert with_qd.ols.relative_residual < without.ols.relative_residual
