"""A log as real arms write it, identified with no conversion code: a jittered clock with
dropped samples (resampled by default, reported on Experiment.clock and by a warning), motor
currents through Drives (torque constants, gear ratios), and a CSV without a header read by
column index."""

import numpy as np
import pytest

import zerog

RATIOS = np.array([100.0, 100.0, 80.0, 60.0, 50.0, 50.0])
TORQUE_CONSTANTS = np.array([0.11, 0.11, 0.09, 0.05, 0.04, 0.04])


@pytest.fixture(scope="module")
def model():
    return zerog.Model.default_robot()


@pytest.fixture(scope="module")
def design(model):
    return zerog.design_excitation(model, max_iterations=0, seed=4)


def jittered_times(period, count, jitter=0.2, drop=0.03, seed=3):
    """A logger's clock: stamps ±jitter of a period off the grid, a fraction dropped."""
    rng = np.random.default_rng(seed)
    t = (np.arange(count) + rng.uniform(-jitter, jitter, count)) * period
    keep = rng.uniform(size=count) >= drop
    keep[[0, -1]] = True
    return t[keep] - t[0]


def log_at(model, design, t):
    q, qd, qdd = design.reference().sample(t)
    return q, model.inverse_dynamics(q, qd, qdd)


PROCESSING = {"position_filter": (4, 30.0), "border": 20}


def test_a_jittered_clock_is_resampled_and_reported(model, design):
    t = jittered_times(0.001, 3000)
    q, tau = log_at(model, design, t)
    with pytest.warns(UserWarning, match="resampled"):
        e = zerog.Experiment(t, q, tau)
    c = e.clock
    assert c.resampled and c.samples_in == len(t) and c.samples_out == len(e)
    assert abs(c.period - 0.001) < 1e-4 and c.mean_period > c.median_period
    assert c.largest_gap > 1.5 * c.period
    assert np.allclose(np.diff(e.time), c.period)
    # The same model as from a clean log: predicted torques on a clean held-out log agree to
    # a small fraction of the torques: 0.3 %, the natural spline end condition and the shorter
    # span of the resampled log acting at its last samples (measured 0.10 %).
    grid = np.arange(3000) * 0.001
    clean = zerog.Experiment(grid, *log_at(model, design, grid))
    assert not clean.clock.resampled
    a = zerog.identify(model, e, **PROCESSING)
    b = zerog.identify(model, clean, **PROCESSING)
    pairs = list(zip(a.predict(clean, "ols"), b.predict(clean, "ols")))
    gap = np.sqrt(sum(np.sum((x - y) ** 2) for (_, x), (_, y) in pairs))
    total = np.sqrt(sum(np.sum(m ** 2) for (m, _), _ in pairs))
    assert gap <= 3e-3 * total
    # As logged, the filters refuse it, naming a sample off the grid.
    raw = zerog.Experiment(t, q, tau, clock="as_logged")
    assert not raw.clock.resampled
    with pytest.raises(zerog.IdentifyError, match="non-uniform: sample"):
        zerog.identify(model, raw, **PROCESSING)


def test_a_long_gap_and_bad_options_are_named():
    t = np.arange(100) * 0.001
    t[60:] += 0.02
    with pytest.raises(zerog.IdentifyError, match="sample 60"):
        zerog.Experiment(t + 1e-5 * (np.arange(100) % 2), np.zeros((100, 1)))
    with pytest.raises(ValueError, match="clock"):
        zerog.Experiment(t, np.zeros((100, 1)), clock="resampled")
    with pytest.raises(zerog.IdentifyError, match="at most the log's mean interval"):
        zerog.Experiment(t + 1e-5 * (np.arange(100) % 2), np.zeros((100, 1)), resample_period=0.1,
                         max_gap_periods=100.0)


def test_currents_identify_through_drives(model, design):
    t = np.arange(3000) * 0.001
    q, tau = log_at(model, design, t)
    currents = tau / (RATIOS * TORQUE_CONSTANTS)
    drives = zerog.Drives(RATIOS, torque_constants=TORQUE_CONSTANTS, positions="joint")
    assert drives.dof == 6 and drives.positions == "joint"
    from_currents = zerog.Experiment(t, q, currents, drives=drives)
    assert np.allclose(from_currents.tau, tau, rtol=1e-12, atol=1e-9)
    assert np.array_equal(from_currents.q, q)
    a = zerog.identify(model, from_currents, **PROCESSING)
    b = zerog.identify(model, zerog.Experiment(t, q, tau), **PROCESSING)
    assert np.allclose(a.ols.values, b.ols.values, rtol=1e-8, atol=1e-9)
    # Motor encoders: q_m = R q.
    motor = zerog.Experiment(t, q * RATIOS, currents, drives=zerog.Drives(RATIOS, torque_constants=TORQUE_CONSTANTS))
    assert np.allclose(motor.q, q, rtol=1e-12, atol=1e-12)
    with pytest.raises(zerog.IdentifyError, match="invertible"):
        zerog.Drives(matrix=[[1.0, 0.0], [1.0, 0.0]])
    with pytest.raises(zerog.IdentifyError, match="torque constant of motor 2"):
        zerog.Drives([1.0, 1.0], torque_constants=[1.0, 0.0])


def test_a_headerless_csv_by_column_index(model, design, tmp_path):
    t = jittered_times(0.001, 1500)
    q, tau = log_at(model, design, t)
    path = tmp_path / "log.csv"
    np.savetxt(path, np.column_stack([t, q, tau / (RATIOS * TORQUE_CONSTANTS)]), delimiter=",")
    drives = zerog.Drives(RATIOS, torque_constants=TORQUE_CONSTANTS, positions="joint")
    with pytest.warns(UserWarning, match="resampled"):
        e = zerog.Experiment.from_csv(path, q=list(range(1, 7)), tau=list(range(7, 13)), time=0,
                                      header=False, drives=drives)
    assert e.clock.resampled and e.dof == 6
    direct = zerog.Experiment(t, q, tau)
    assert np.allclose(e.q, direct.q, atol=1e-12) and np.allclose(e.tau, direct.tau, rtol=1e-9, atol=1e-9)
    with pytest.raises(ValueError, match="column index -1"):
        zerog.Experiment.from_csv(path, q=[-1], time=0, header=False)
    with pytest.raises(zerog.IdentifyError, match="an index below 13"):
        zerog.Experiment.from_csv(path, q=[13], time=0, header=False)
    with pytest.raises(zerog.IdentifyError, match="no column named 'q_1'.*no header"):
        zerog.Experiment.from_csv(path, q=["q_1"], time=0, header=False)
