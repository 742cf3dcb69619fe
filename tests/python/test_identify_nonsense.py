"""Nonsense data are refused or flagged before they become a model: all-zero or constant
torques, too few samples, a condition number or a held-out error beyond a stated limit, a joint
whose torque is zero; relative errors against zero torque are undefined (NaN), not 0;
design_excitation checks every option up front; epoch time stamps are uniform; an experiment
too large for memory is a MemoryError."""

import math
import os
import subprocess
import sys
import textwrap

import numpy as np
import pytest

import zerog


@pytest.fixture(scope="module")
def model():
    return zerog.Model.default_robot()


@pytest.fixture(scope="module")
def design(model):
    return zerog.design_excitation(model, max_iterations=0, seed=4)


def experiment(model, design, samples=1500, t0=0.0, noise=0.0, tau=None):
    """Samples of ``design``'s trajectory over one period; torques from eq. (1) (plus noise)
    unless given."""
    t = np.linspace(0.0, design.period, samples, endpoint=False)
    q, qd, qdd = design.reference().sample(t)
    if tau is None:
        tau = model.inverse_dynamics(q, qd, qdd)
        tau = tau + noise * np.random.default_rng(1).standard_normal(tau.shape)
    return zerog.Experiment(t + t0, q, tau, qd=qd, qdd=qdd)


def codes(warnings):
    return [w.code for w in warnings]


def test_good_data_carry_no_warning(model, design):
    ident = zerog.identify(model, experiment(model, design, noise=0.5))
    assert ident.warnings == []
    assert ident.limits == {
        "max_condition": 1e7,
        "min_rows_per_parameter": 20.0,
        "max_relative_residual": 0.5,
        "max_validation_error": 1.0,
    }
    assert ident.validate(experiment(model, design, noise=0.5)).warnings == []


def test_all_zero_torque_is_refused(model, design):
    with pytest.raises(zerog.IdentifyError, match="tau: 0 at every sample of every joint; expected measured joint torques"):
        zerog.identify(model, experiment(model, design, tau=np.zeros((1500, 6))))


def test_constant_torque_is_refused(model, design):
    with pytest.raises(zerog.IdentifyError, match="tau: constant on every joint"):
        zerog.identify(model, experiment(model, design, tau=np.full((1500, 6), 3.0)))


def test_a_joint_whose_torque_is_zero_is_named(model, design):
    good = experiment(model, design)
    tau = good.tau.copy()
    tau[:, 3] = 0.0
    ident = zerog.identify(model, experiment(model, design, tau=tau))
    (w,) = [w for w in ident.warnings if w.code == "joint_torque_zero"]
    assert w.joint == 3
    assert "joint 4 is 0 at every sample" in w.message
    assert "joint_torque_zero" in str(w) and "joint_torque_zero" in repr(ident)


def test_too_few_samples_for_the_rank(model, design):
    # 100 samples: 600 equations for 52 base parameters, accepted before without a word.
    ident = zerog.identify(model, experiment(model, design, samples=100, noise=0.5))
    (w,) = [w for w in ident.warnings if w.code == "few_samples_per_parameter"]
    assert w.value == pytest.approx(ident.rows / ident.rank)
    assert w.limit == 20.0
    # Fewer equations than base parameters: no estimate at all.
    with pytest.raises(zerog.IdentifyError, match="at least 53 needed"):
        zerog.identify(model, experiment(model, design, samples=8))


def test_a_condition_number_beyond_the_limit_is_flagged(model, design):
    ident = zerog.identify(model, experiment(model, design, noise=0.5), max_condition=10.0)
    (w,) = [w for w in ident.warnings if w.code == "ill_conditioned"]
    assert (w.value, w.limit) == (ident.ols.condition_number, 10.0)
    assert zerog.identify(model, experiment(model, design, noise=0.5), max_condition=math.inf).warnings == []
    with pytest.raises(zerog.IdentifyError, match="max_condition is -1"):
        zerog.identify(model, experiment(model, design), max_condition=-1.0)


def test_torque_unrelated_to_the_motion_is_a_poor_fit(model, design):
    noise = np.random.default_rng(3).uniform(-100, 100, (1500, 6))
    ident = zerog.identify(model, experiment(model, design, tau=noise))
    assert "poor_fit" in codes(ident.warnings)
    assert math.isfinite(ident.ols.relative_residual)


def test_validation_against_zero_torque_is_undefined(model, design):
    ident = zerog.identify(model, experiment(model, design, noise=0.5))
    held_out = experiment(model, design)
    tau = held_out.tau.copy()
    tau[:, 2] = 0.0
    e = ident.validate(experiment(model, design, tau=tau))
    assert math.isnan(e.joint_relative[2])
    assert e.joint_rms[2] > 1.0  # the absolute error stays
    # (Joint 3's torque is large: predicting it where zero was measured also exceeds 100 %.)
    assert [(w.code, w.joint) for w in e.warnings] == [("validation_torque_zero", 2), ("validation_error_high", None)]
    e = ident.validate(experiment(model, design, tau=np.zeros((1500, 6))))
    assert math.isnan(e.global_relative)  # not 0.0
    assert np.all(e.joint_rms > 0)
    assert ("validation_torque_zero", None) in [(w.code, w.joint) for w in e.warnings]


def test_a_held_out_error_beyond_the_limit_is_flagged(model, design):
    ident = zerog.identify(model, experiment(model, design, noise=0.5))
    wrong = -ident.ols.full_vector
    e = ident.validate(experiment(model, design), wrong)
    assert e.global_relative == pytest.approx(2.0, rel=1e-3)
    (w,) = e.warnings
    assert (w.code, w.limit) == ("validation_error_high", 1.0)
    assert ident.validate(experiment(model, design), wrong, max_relative_error=3.0).warnings == []
    assert codes(ident.validate(experiment(model, design), max_relative_error=1e-9).warnings) == [
        "validation_error_high"
    ]


@pytest.mark.parametrize(
    "options, words",
    [
        ({"step_bound": math.nan}, "step bound [rad/s] is NaN"),
        ({"step_bound": -1.0}, "step bound [rad/s] is -1"),
        ({"harmonics": 11}, "the controllers' Fourier reference holds at most 10 harmonics"),
        ({"fundamental": 1e-300}, "fundamental frequency [rad/s] is"),
        ({"fundamental": math.inf}, "fundamental frequency [rad/s] is inf"),
        ({"margin": math.nan}, "limit margin is NaN"),
        ({"grid_points": 10}, "grid points is 10"),
    ],
)
def test_design_options_are_checked_up_front(model, options, words):
    with pytest.raises(zerog.IdentifyError) as info:
        zerog.design_excitation(model, max_iterations=0, **options)
    assert words in str(info.value)


def test_the_largest_harmonic_count_runs_as_a_reference(model):
    d = zerog.design_excitation(model, harmonics=zerog.MAX_HARMONICS, max_iterations=0)
    assert math.isfinite(d.condition)
    assert d.reference().sample(0.0)[0].shape == (6,)


def test_epoch_time_stamps_are_uniform(model, design):
    filtered = {"position_filter": (4, 20.0), "border": 20}
    from_zero = zerog.identify(model, experiment(model, design), **filtered)
    epoch = zerog.identify(model, experiment(model, design, t0=1.7e9), **filtered)
    # The same model, to what the stamps' resolution allows (the period is known to ~1e-8 of
    # it): the torques both predict agree far within the data's own residual.
    held_out = experiment(model, design)
    for (measured, a), (_, b) in zip(epoch.predict(held_out, "ols"), from_zero.predict(held_out, "ols")):
        assert np.linalg.norm(a - b) <= 1e-5 * np.linalg.norm(measured)
    # Real jitter (one stamp a tenth of a period late) is named by its sample when the clock
    # is taken as logged; by default it is resampled (test_experiment_inputs.py).
    e = experiment(model, design, t0=1.7e9)
    t = e.time.copy()
    t[417] += 0.1 * (t[1] - t[0])
    jittered = zerog.Experiment(t, e.q, e.tau, qd=e.qd, qdd=e.qdd, clock="as_logged")
    with pytest.raises(zerog.IdentifyError, match="non-uniform: sample 417 is"):
        zerog.identify(model, jittered, **filtered)
    with pytest.warns(UserWarning, match="resampled"):
        assert zerog.Experiment(t, e.q, e.tau, qd=e.qd, qdd=e.qdd).clock.resampled


def test_repeated_or_backward_time_names_the_sample():
    t = 1.7e9 + 0.001 * np.arange(10)
    t[6] = t[5]
    with pytest.raises(zerog.IdentifyError, match=r"sample 6 repeats the stamp of sample 5"):
        zerog.Experiment(t, np.zeros((10, 1)))
    t[6] = t[5] - 1.0
    with pytest.raises(zerog.IdentifyError, match=r"time goes back by 1(\.0)? s at sample 6"):
        zerog.Experiment(t, np.zeros((10, 1)))


def test_an_experiment_whose_w_exceeds_memory_is_identified_and_predicted_streamed():
    # The case: 10^6 samples of q only under a 2 GB address-space cap, where W alone
    # needs 3.7 GB. identify streams its equations (W never exists) and so does predict,
    # which keeps only the two torque series per joint: both succeed. In a child process, so
    # the cap does not reach this one.
    code = textwrap.dedent(
        """
        import resource, numpy as np, zerog
        resource.setrlimit(resource.RLIMIT_AS, (2 << 30, 2 << 30))
        n = 10**6
        t = np.arange(n) * 1e-3
        q = np.sin(np.outer(t, np.arange(1, 7)))
        tau = np.cos(np.outer(t, np.arange(1, 7)))
        experiment = zerog.Experiment(t, q, tau)
        identification = zerog.identify(zerog.Model.default_robot(), experiment, check_excitation=False)
        assert identification.rows == 6 * (n - 2), identification.rows
        pairs = identification.predict(experiment)
        assert len(pairs) == 6
        for j, (measured, predicted) in enumerate(pairs):
            assert measured.shape == predicted.shape == (n - 2,), (j, measured.shape, predicted.shape)
            assert np.array_equal(measured, tau[1:-1, j]), j
            assert np.all(np.isfinite(predicted)), j
        print("predicted", sum(len(p) for _, p in pairs))
        """
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=os.environ, timeout=300)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == f"predicted {6 * (10**6 - 2)}", out.stdout + out.stderr
