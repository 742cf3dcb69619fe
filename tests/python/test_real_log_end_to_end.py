"""A user's real log, end to end, with no conversion code beyond reading the arrays: three
training files and a held-out one, each on a jittered 1 kHz clock with dropped samples, motor
currents in a CSV without a header, torque offsets in the drives. The README's example is this
test's user code."""

import numpy as np
import pytest

import zerog

RATIOS = np.array([100.0, 100.0, 80.0, 60.0, 50.0, 50.0])
TORQUE_CONSTANTS = np.array([0.11, 0.11, 0.09, 0.05, 0.04, 0.04])
#: The drives' constant torques [N m], which the model does not know.
OFFSETS = np.array([60.0, -45.0, 25.0, 4.0, -3.0, 1.5])
#: Torque noise, 0.5 % of each joint's RMS torque on this motion.
NOISE = 0.005


def jittered_clock(rng, seconds, period=0.001, jitter=0.2, drop=0.03):
    count = int(round(seconds / period))
    t = (np.arange(count) + rng.uniform(-jitter, jitter, count)) * period
    keep = rng.uniform(size=count) >= drop
    keep[[0, -1]] = True
    return t[keep] - t[0]


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """The logs the arm wrote: time, joint positions, motor currents; no header."""
    model = zerog.Model.default_robot()
    reference = zerog.design_excitation(model, max_iterations=0, seed=4).reference()
    folder = tmp_path_factory.mktemp("logs")
    paths = []
    for k in range(4):
        rng = np.random.default_rng(10 + k)
        t = jittered_clock(rng, 4.0)
        q, qd, qdd = reference.sample(2.5 * k + t)
        tau = model.inverse_dynamics(q, qd, qdd) + OFFSETS
        tau += rng.normal(size=tau.shape) * NOISE * np.sqrt(np.mean(tau**2, axis=0))
        path = folder / f"run{k + 1}.csv"
        np.savetxt(path, np.column_stack([t, q, tau / (RATIOS * TORQUE_CONSTANTS)]), delimiter=",")
        paths.append(path)
    return paths


def test_a_jittered_multi_file_current_log_identifies_a_model_the_controllers_can_use(files):
    # The user's code: the drives once, the files as they are.
    model = zerog.Model.default_robot()
    drives = zerog.Drives(RATIOS, torque_constants=TORQUE_CONSTANTS, positions="joint")

    def read(path):
        return zerog.Experiment.from_csv(path, time=0, q=range(1, 7), tau=range(7, 13),
                                         header=False, drives=drives)

    with pytest.warns(UserWarning, match="resampled"):
        runs = [read(p) for p in files[:3]]
        held_out = read(files[3])
    ident = zerog.identify(model, runs, position_filter=(4, 30.0), border=20, torque_offsets=True)
    estimate = ident.consistent(model)

    # Every clock was resampled onto the logger's 1 ms grid.
    for run in runs:
        assert run.clock.resampled and abs(run.clock.period - 0.001) < 1e-4
    assert estimate.status == "converged"
    # The offsets are in the model the controllers get. Joint 1's axis is vertical, so its
    # offset is separated from everything else and found to the noise (measured 0.004 N m
    # off; 0.5 N m allows ten times the noise's average over 12 s). On joints 2-6 a constant
    # torque and the gravity moments are told apart only by the range of motion, so each
    # joint's offset is not asserted; what they predict together is, below.
    assert abs(estimate.model.torque_offsets[0] - OFFSETS[0]) < 0.5
    # Validating the model and validating the estimate's parameters is the same thing.
    by_model = ident.validate(held_out, estimate.model)
    by_parameters = ident.validate(held_out, estimate.parameters)
    assert np.allclose(by_model.joint_relative, by_parameters.joint_relative, rtol=1e-9, atol=1e-12)
    # The held-out file, every sample, is predicted to about its noise: 0.5 % of the RMS torque
    # plus what the resampling's spline misses between jittered stamps; 2 % allows for both.
    assert by_model.global_relative < 0.02, by_model.global_relative
    assert not by_model.warnings
    # The model is one a controller takes: a positive definite mass matrix along the motion.
    for q in held_out.q[::500]:
        assert np.all(np.linalg.eigvalsh(estimate.model.mass_matrix(q)) > 0)
