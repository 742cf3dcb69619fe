//! Hard cases on the data side, from the real TX40 log: a logger's jittered clock with dropped
//! samples (taken from the 5 kHz log), and motor currents instead of torques. With the
//! experiment's options (resampling, drives) each identifies the base parameters the clean
//! log gives. The builders are in `real_logs` for other suites to use.

mod support;

use support::tx40 as real_logs;

use real_logs::{
    jitter_clock, subsample, subsample_from, to_currents, tx40_drives, tx40_joint_record,
    tx40_layout, tx40_model, tx40_motor_log, tx40_processing,
};
use zerog_identify::{
    BaseParameterOptions, BaseParameters, ClockHandling, CompressedEquations, ExperimentOptions,
    ExperimentRecord, IdentifyError, LeastSquaresEstimate, ordinary_least_squares,
    process_experiment,
};

/// The nominal period of the jittered logger: every 10th sample of the 5 kHz log (500 Hz),
/// so a ±20 % jitter moves a stamp by up to two source samples.
const EVERY: usize = 10;
const LOGGER_PERIOD: f64 = 0.002;
/// Made-up torque constants (N·m/A) of the six motors.
const TORQUE_CONSTANTS: [f64; 6] = [0.46, 0.46, 0.33, 0.21, 0.19, 0.12];

fn drives() -> ExperimentOptions {
    ExperimentOptions {
        drives: Some(tx40_drives()),
        ..Default::default()
    }
}

/// The compressed equations of a joint-side record at `period`.
fn equations(record: &ExperimentRecord, period: f64) -> CompressedEquations {
    let data = process_experiment(
        &tx40_model(),
        &tx40_layout(),
        record,
        &tx40_processing(period),
    )
    .unwrap();
    CompressedEquations::new(&data)
}

fn base_of(equations: &CompressedEquations) -> BaseParameters {
    let layout = tx40_layout();
    let combined = equations.combined(None);
    BaseParameters::new(
        combined.as_ref().subcols(0, layout.count()),
        &layout,
        BaseParameterOptions::default(),
    )
    .unwrap()
}

/// `‖W (x − y)‖ / ‖W x − τ‖`: how far apart two estimates' predicted torques are on `equations`,
/// against the fit's own residual.
fn prediction_gap(
    equations: &CompressedEquations,
    base: &BaseParameters,
    x: &LeastSquaresEstimate,
    y: &LeastSquaresEstimate,
) -> f64 {
    let (fx, fy) = (x.full_vector(base), y.full_vector(base));
    let combined = equations.combined(None);
    let n = fx.len();
    let (mut gap, mut residual) = (0.0, 0.0);
    for r in 0..combined.nrows() {
        let row = |p: &[f64]| (0..n).map(|c| combined[(r, c)] * p[c]).sum::<f64>();
        gap += (row(&fx) - row(&fy)).powi(2);
        residual += (row(&fx) - combined[(r, n)]).powi(2);
    }
    (gap / residual).sqrt()
}

#[test]
fn a_jittered_clock_with_dropped_samples_identifies_like_the_clean_log() {
    let log = tx40_motor_log();
    let jittered = jitter_clock(&log, EVERY, 0.2, 0.03, 7);
    // As logged, the filters refuse it by its first stamp off the grid.
    let as_logged = ExperimentOptions {
        clock: ClockHandling::AsLogged,
        ..drives()
    };
    let (raw, clock) = tx40_joint_record(jittered.clone(), &as_logged);
    assert!(!clock.resampled);
    let model = tx40_model();
    let e = process_experiment(
        &model,
        &tx40_layout(),
        &raw,
        &tx40_processing(LOGGER_PERIOD),
    )
    .unwrap_err();
    assert!(matches!(e, IdentifyError::InvalidArgument { .. }), "{e}");
    assert!(e.to_string().contains("non-uniform"), "{e}");

    // By default it is resampled, and the report says how.
    let (resampled, clock) = tx40_joint_record(jittered.clone(), &drives());
    println!("{clock}");
    assert!(clock.resampled);
    assert_eq!(clock.samples_in, jittered.len());
    assert_eq!(clock.samples_out, resampled.len());
    // The nominal period is found though 3 % of the samples are missing (the mean is longer).
    assert!((clock.period - LOGGER_PERIOD).abs() < 1e-9, "{clock:?}");
    assert!(clock.mean_period > 1.02 * LOGGER_PERIOD, "{clock:?}");
    assert!(clock.largest_gap >= 1.8 * LOGGER_PERIOD, "{clock:?}");

    let (clean, _) = tx40_joint_record(subsample(&log, EVERY), &drives());
    let clean_equations = equations(&clean, LOGGER_PERIOD);
    let base = base_of(&clean_equations);
    let clean_ols = ordinary_least_squares(&clean_equations, &base).unwrap();
    let jittered_ols =
        ordinary_least_squares(&equations(&resampled, LOGGER_PERIOD), &base).unwrap();
    // The yardstick: the same clean logger at another phase (every 10th sample from the 5th)
    // saw other source samples, so other noise; its estimate differs from the clean one by
    // the estimate's own sampling noise, which the jittered logger cannot beat.
    let (other_phase, _) = tx40_joint_record(subsample_from(&log, EVERY / 2, EVERY), &drives());
    let phase_ols = ordinary_least_squares(&equations(&other_phase, LOGGER_PERIOD), &base).unwrap();
    let worst_sigma = |x: &LeastSquaresEstimate| -> f64 {
        x.values
            .iter()
            .zip(&clean_ols.values)
            .zip(&clean_ols.standard_deviation)
            .fold(0.0_f64, |m, ((a, b), s)| m.max((a - b).abs() / s))
    };
    let (worst, phase_worst) = (worst_sigma(&jittered_ols), worst_sigma(&phase_ols));
    let gap = prediction_gap(&clean_equations, &base, &clean_ols, &jittered_ols);
    let phase_gap = prediction_gap(&clean_equations, &base, &clean_ols, &phase_ols);
    println!(
        "{} base parameters; relative residual clean {:.5}, other phase {:.5}, jittered {:.5}; worst difference from clean: jittered {worst:.2} σ, other phase {phase_worst:.2} σ; predicted torques apart: jittered {:.2} %, other phase {:.2} % of the residual",
        base.rank(),
        clean_ols.relative_residual,
        phase_ols.relative_residual,
        jittered_ols.relative_residual,
        100.0 * gap,
        100.0 * phase_gap
    );
    // The jittered, gappy log resampled is as close to the clean one as the clean one at
    // another phase is (within 1.5 times that spread): what is left is sampling noise, not
    // the resampling.
    assert!(worst <= 1.5 * phase_worst, "{worst} σ vs {phase_worst} σ");
    assert!(gap <= 1.5 * phase_gap, "{gap} vs {phase_gap}");
    // The fit itself is a little worse (measured +7 %): the logger sampled the torques' noise
    // without an anti-alias filter, and a spline between jittered stamps does not reproduce
    // that aliased noise sample by sample as a uniform logger's samples do. Bounded at 10 %.
    assert!(
        jittered_ols.relative_residual <= 1.10 * clean_ols.relative_residual,
        "{} vs {}",
        jittered_ols.relative_residual,
        clean_ols.relative_residual
    );
}

#[test]
fn currents_with_torque_constants_identify_like_torques() {
    let log = subsample(&tx40_motor_log(), EVERY);
    let currents = to_currents(&log, &TORQUE_CONSTANTS);
    let with_constants = ExperimentOptions {
        drives: Some(
            tx40_drives()
                .with_torque_constants(&TORQUE_CONSTANTS)
                .unwrap(),
        ),
        ..Default::default()
    };
    let (from_torques, _) = tx40_joint_record(log, &drives());
    let (from_currents, _) = tx40_joint_record(currents, &with_constants);
    let torque_equations = equations(&from_torques, LOGGER_PERIOD);
    let base = base_of(&torque_equations);
    let a = ordinary_least_squares(&torque_equations, &base).unwrap();
    let b = ordinary_least_squares(&equations(&from_currents, LOGGER_PERIOD), &base).unwrap();
    // i = τ/k then k·i rounds each torque by an ulp or two; the estimate moves by that times
    // the regressor's condition number (a few hundred): far below 1e-9 of each value.
    for (x, y) in a.values.iter().zip(&b.values) {
        assert!((x - y).abs() <= 1e-9 * x.abs().max(1e-3), "{x} vs {y}");
    }
}

#[test]
fn a_jittered_current_log_needs_only_the_options() {
    // Both at once: drives and resampling commute (the drives act on each sample alone), so
    // the jittered current log gives the jittered torque log's record.
    let log = tx40_motor_log();
    let jittered = jitter_clock(&log, EVERY, 0.2, 0.03, 11);
    let options = ExperimentOptions {
        drives: Some(
            tx40_drives()
                .with_torque_constants(&TORQUE_CONSTANTS)
                .unwrap(),
        ),
        ..Default::default()
    };
    let (from_currents, clock) =
        tx40_joint_record(to_currents(&jittered, &TORQUE_CONSTANTS), &options);
    let (from_torques, _) = tx40_joint_record(jittered, &drives());
    assert!(clock.resampled);
    assert_eq!(from_currents.len(), from_torques.len());
    assert_eq!(from_currents.time(), from_torques.time());
    for (a, b) in from_currents
        .tau()
        .unwrap()
        .iter()
        .flatten()
        .zip(from_torques.tau().unwrap().iter().flatten())
    {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}

#[test]
fn a_record_carries_its_drives() {
    use zerog_record::{Record, RecordWriter, RunMetadata, WriterOptions, read_record};
    // A motor-side current log of the TX40's first 2000 samples, its drives in the metadata.
    let log = to_currents(&tx40_motor_log().slice(0..2000).unwrap(), &TORQUE_CONSTANTS);
    let drives = tx40_drives()
        .with_torque_constants(&TORQUE_CONSTANTS)
        .unwrap();
    let names = (1..=6).map(|j| format!("joint_{j}")).collect();
    let mut record = Record::new(RunMetadata {
        drives: Some(drives.to_record_drives()),
        ..RunMetadata::new("tx40", names)
    });
    let js = &mut record.joint_state;
    for k in 0..log.len() {
        js.time_ns.push((log.time()[k] * 1e9).round() as u64);
        for j in 0..6 {
            js.q.push(log.q()[j][k]);
            js.qd.push(f64::NAN);
            js.tau.push(log.tau().unwrap()[j][k]);
        }
    }
    let path = std::env::temp_dir().join(format!("zerog_h13b_drives_{}.mcap", std::process::id()));
    let mut w = RecordWriter::create(&path, &record.metadata, &WriterOptions::default()).unwrap();
    w.write_record(&record).unwrap();
    w.finish().unwrap();
    let back = read_record(&path).unwrap();
    std::fs::remove_file(&path).unwrap();
    assert_eq!(back.metadata.drives, record.metadata.drives);
    let from_record = ExperimentRecord::from_run_record(&back).unwrap();
    let by_hand = drives.to_joint_side(log).unwrap();
    for (a, b) in from_record
        .q()
        .iter()
        .chain(from_record.tau().unwrap())
        .flatten()
        .zip(by_hand.q().iter().chain(by_hand.tau().unwrap()).flatten())
    {
        assert!((a - b).abs() <= 1e-12 * b.abs().max(1.0), "{a} vs {b}");
    }
}
