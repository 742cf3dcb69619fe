//! Every user error gives a typed error that says what was wrong and where.

use zerog_dynamics::Model;
use zerog_identify::{
    CsvColumns, CsvTable, DriveTerms, ExcitationLimits, ExcitationOptions, ExperimentRecord,
    FourierTrajectory, IdentificationOptions, IdentifyError, IdentifyLimits, IdentifyWarning,
    ParameterLayout, Processing, SimulationOptions, SplitMix64, WarningCode, identify,
    prediction_errors, prediction_errors_within, process_experiment, random_feasible_coefficients,
    simulate_experiment, uniform_time,
};

fn layout() -> ParameterLayout {
    ParameterLayout::new(6, DriveTerms::none()).unwrap()
}

fn signals(samples: usize) -> Vec<Vec<f64>> {
    (0..6)
        .map(|j| {
            (0..samples)
                .map(|k| (0.01 * k as f64 * (j + 1) as f64).sin())
                .collect()
        })
        .collect()
}

#[test]
fn lengths_that_disagree() {
    let mut q = signals(10);
    q[3].pop();
    let e = ExperimentRecord::new(uniform_time(10, 0.01), q).unwrap_err();
    assert_eq!(
        e,
        IdentifyError::LengthMismatch {
            what: "q of joint 4".into(),
            expected: 10,
            found: 9
        }
    );
    assert_eq!(e.to_string(), "q of joint 4: length 9, expected 10");
    let record = ExperimentRecord::new(uniform_time(10, 0.01), signals(10)).unwrap();
    let e = record.with_torques(signals(11)).unwrap_err();
    assert_eq!(e.to_string(), "tau of joint 1: length 11, expected 10");
}

#[test]
fn nan_or_inf_samples() {
    let mut tau = signals(10);
    tau[1][7] = f64::NAN;
    let record = ExperimentRecord::new(uniform_time(10, 0.01), signals(10)).unwrap();
    let e = record.clone().with_torques(tau).unwrap_err();
    assert_eq!(
        e.to_string(),
        "tau of joint 2: sample 7 is NaN, expected a finite number"
    );
    let mut qd = signals(10);
    qd[5][0] = f64::NEG_INFINITY;
    let e = record.with_velocities(qd).unwrap_err();
    assert!(
        matches!(e, IdentifyError::NonFinite { index: 0, .. }),
        "{e}"
    );
    let table = CsvTable::parse("t,a\n0,1\n0.1,inf\n", "log.csv").unwrap();
    let columns = CsvColumns {
        time: Some("t".into()),
        q: vec!["a".into()],
        ..Default::default()
    };
    let e = ExperimentRecord::from_table(&table, &columns).unwrap_err();
    assert_eq!(
        e.to_string(),
        "q of joint 1: sample 1 is inf, expected a finite number"
    );
}

#[test]
fn time_that_is_not_increasing() {
    let mut t = uniform_time(10, 0.01);
    t[4] = t[3];
    let e = ExperimentRecord::new(t, signals(10)).unwrap_err();
    assert!(matches!(
        e,
        IdentifyError::TimeNotIncreasing { index: 4, .. }
    ));
    assert!(
        e.to_string()
            .starts_with("time: sample 4 is 0.03 s after 0.03 s"),
        "{e}"
    );
}

#[test]
fn malformed_csv_and_missing_columns() {
    let e = CsvTable::parse("a,b\n1,2\n3\n", "log.csv").unwrap_err();
    assert_eq!(
        e.to_string(),
        "log.csv, line 3: 1 fields, expected 2 as in the header"
    );
    let table = CsvTable::parse("a,b\n1,2\n3,4\n", "log.csv").unwrap();
    let columns = CsvColumns {
        sample_period: Some(0.1),
        q: vec!["a".into(), "c".into()],
        ..Default::default()
    };
    let e = ExperimentRecord::from_table(&table, &columns).unwrap_err();
    assert_eq!(
        e.to_string(),
        "log.csv: no column named 'c' (the header has: a, b)"
    );
    let e = CsvTable::read("/nonexistent/log.csv").unwrap_err();
    assert!(matches!(e, IdentifyError::Io { .. }));
}

fn moving(joints: &[usize], samples: usize) -> ExperimentRecord {
    let model = Model::<f64, 6>::default_robot();
    let mut rng = SplitMix64::new(2);
    let traj = FourierTrajectory {
        fundamental: 1.0,
        a: (0..6)
            .map(|j| {
                (0..3)
                    .map(|_| {
                        if joints.contains(&j) {
                            rng.uniform(-0.3, 0.3)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect(),
        b: (0..6)
            .map(|j| {
                (0..3)
                    .map(|_| {
                        if joints.contains(&j) {
                            rng.uniform(-0.3, 0.3)
                        } else {
                            0.0
                        }
                    })
                    .collect()
            })
            .collect(),
        offset: vec![0.1, -0.5, 0.6, 0.2, 0.3, 0.1],
    };
    let options = SimulationOptions {
        samples,
        ..SimulationOptions::default()
    };
    simulate_experiment(&model, &traj, &options).unwrap()
}

#[test]
fn fewer_samples_than_parameters() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 4);
    let e = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap_err();
    assert!(
        matches!(e, IdentifyError::TooFewSamples { found: 24, .. }),
        "{e}"
    );
    assert!(
        e.to_string()
            .starts_with("identification (equations after processing): 24 samples"),
        "{e}"
    );
}

#[test]
fn a_trajectory_that_does_not_excite() {
    let model = Model::<f64, 6>::default_robot();
    // Only joint 1 moves: most inertial combinations of the wrist are never seen.
    let record = moving(&[0], 400);
    let e = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap_err();
    match &e {
        IdentifyError::RankDeficient { rank, needed, .. } => assert!(rank < needed),
        other => panic!("expected RankDeficient, got {other}"),
    }
    assert!(
        e.to_string()
            .contains("does not excite the dynamics enough"),
        "{e}"
    );
}

#[test]
fn processing_options_that_do_not_fit() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 300);
    let options = IdentificationOptions {
        processing: Processing {
            velocity_threshold: Some(vec![0.1; 5]),
            ..Processing::default()
        },
        ..IdentificationOptions::default()
    };
    let e = identify(&model, &layout(), &record, &options).unwrap_err();
    assert_eq!(e.to_string(), "velocity thresholds: length 5, expected 6");
    let options = IdentificationOptions {
        processing: Processing {
            position_filter: Some((4, 600.0)),
            ..Processing::default()
        },
        ..IdentificationOptions::default()
    };
    let e = identify(&model, &layout(), &record, &options).unwrap_err();
    assert!(
        e.to_string().starts_with("Butterworth cutoff [Hz] is 600"),
        "{e}"
    );
}

#[test]
fn limits_that_no_trajectory_can_meet() {
    let mut limits = ExcitationLimits::paper();
    limits.position[1] = (0.5, 0.2);
    let e = random_feasible_coefficients(
        &limits,
        &ExcitationOptions::default(),
        &mut SplitMix64::new(1),
    )
    .unwrap_err();
    assert!(matches!(
        e,
        IdentifyError::InfeasibleLimits { joint: 1, .. }
    ));
    assert_eq!(
        e.to_string(),
        "joint 2: no trajectory meets the limits: position range [0.5, 0.2] is empty"
    );
}

/// `record` with its torques replaced by `tau`.
fn with_torques(record: &ExperimentRecord, tau: Vec<Vec<f64>>) -> ExperimentRecord {
    ExperimentRecord::new(record.time().to_vec(), record.q().to_vec())
        .unwrap()
        .with_velocities(record.qd().unwrap().to_vec())
        .unwrap()
        .with_accelerations(record.qdd().unwrap().to_vec())
        .unwrap()
        .with_torques(tau)
        .unwrap()
}

fn codes(warnings: &[IdentifyWarning]) -> Vec<&'static str> {
    warnings.iter().map(|w| w.code.as_str()).collect()
}

#[test]
fn all_zero_or_all_constant_torque_is_refused() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 400);
    let options = IdentificationOptions::default();
    let zero = with_torques(&record, vec![vec![0.0; 400]; 6]);
    let e = identify(&model, &layout(), &zero, &options).unwrap_err();
    assert!(matches!(e, IdentifyError::Uninformative { .. }), "{e}");
    assert_eq!(
        e.to_string(),
        "tau: 0 at every sample of every joint; expected measured joint torques (a log of zeros holds no dynamics to identify)"
    );
    let constant = with_torques(&record, (0..6).map(|j| vec![j as f64 + 1.5; 400]).collect());
    let e = identify(&model, &layout(), &constant, &options).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("tau: constant on every joint ([1.5, 2.5, 3.5, 4.5, 5.5, 6.5])"),
        "{e}"
    );
}

#[test]
fn a_joint_whose_torque_is_zero_or_constant_is_named() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 400);
    let mut tau = record.tau().unwrap().to_vec();
    tau[2] = vec![0.0; 400];
    tau[4] = vec![7.0; 400];
    let id = identify(
        &model,
        &layout(),
        &with_torques(&record, tau),
        &IdentificationOptions::default(),
    )
    .unwrap();
    let zero = &id.warnings[0];
    assert_eq!(zero.code, WarningCode::JointTorqueZero);
    assert_eq!(zero.joint, Some(2));
    assert!(
        zero.message.contains("joint 3 is 0 at every sample"),
        "{zero}"
    );
    let constant = &id.warnings[1];
    assert_eq!(constant.code.as_str(), "joint_torque_constant");
    assert_eq!((constant.joint, constant.value), (Some(4), 7.0));
    // The good data it was made from carry no warning.
    let good = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    assert!(good.warnings.is_empty(), "{:?}", good.warnings);
}

#[test]
fn few_samples_and_a_high_condition_number_are_flagged() {
    let model = Model::<f64, 6>::default_robot();
    // 100 samples: 600 equations for the default robot's 52 base parameters.
    let record = moving(&[0, 1, 2, 3, 4, 5], 100);
    let id = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    let few = id
        .warnings
        .iter()
        .find(|w| w.code == WarningCode::FewSamplesPerParameter)
        .unwrap_or_else(|| panic!("{:?}", id.warnings));
    assert_eq!(few.limit, 20.0);
    assert!(
        (few.value - id.equations.rows() as f64 / id.base.rank() as f64).abs() < 1e-12,
        "{few}"
    );
    // The same limits the user can move: a condition limit below the data's.
    let record = moving(&[0, 1, 2, 3, 4, 5], 400);
    let options = IdentificationOptions {
        limits: IdentifyLimits {
            max_condition: 2.0,
            ..IdentifyLimits::default()
        },
        ..IdentificationOptions::default()
    };
    let id = identify(&model, &layout(), &record, &options).unwrap();
    assert_eq!(codes(&id.warnings), ["ill_conditioned"]);
    assert_eq!(id.warnings[0].value, id.ols.condition_number);
    assert_eq!(id.warnings[0].limit, 2.0);
    let options = IdentificationOptions {
        limits: IdentifyLimits {
            max_condition: f64::NAN,
            ..IdentifyLimits::default()
        },
        ..IdentificationOptions::default()
    };
    let e = identify(&model, &layout(), &record, &options).unwrap_err();
    assert!(e.to_string().starts_with("max_condition is NaN"), "{e}");
}

#[test]
fn torque_that_is_not_explained_is_a_poor_fit() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 400);
    // Noise unrelated to the motion.
    let mut rng = SplitMix64::new(9);
    let tau = (0..6)
        .map(|_| (0..400).map(|_| rng.uniform(-50.0, 50.0)).collect())
        .collect();
    let id = identify(
        &model,
        &layout(),
        &with_torques(&record, tau),
        &IdentificationOptions::default(),
    )
    .unwrap();
    assert!(
        codes(&id.warnings).contains(&"poor_fit"),
        "{:?}",
        id.warnings
    );
    assert!(id.ols.relative_residual.is_finite());
}

#[test]
fn validation_against_zero_torque_is_undefined_not_zero() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 400);
    let id = identify(
        &model,
        &layout(),
        &record,
        &IdentificationOptions::default(),
    )
    .unwrap();
    let x = id.ols.full_vector(&id.base);
    let mut tau = record.tau().unwrap().to_vec();
    tau[1] = vec![0.0; 400];
    let processing = Processing::default();
    let data =
        process_experiment(&model, &layout(), &with_torques(&record, tau), &processing).unwrap();
    let e = prediction_errors(&data, &x);
    assert!(e.joint_relative[1].is_nan());
    assert!(e.joint_rms[1] > 1.0, "{:?}", e.joint_rms);
    assert!(e.joint_relative[0] < 1e-6);
    assert_eq!(e.warnings[0].code, WarningCode::ValidationTorqueZero);
    assert_eq!(e.warnings[0].joint, Some(1));
    let zero = with_torques(&record, vec![vec![0.0; 400]; 6]);
    let data = process_experiment(&model, &layout(), &zero, &processing).unwrap();
    let e = prediction_errors(&data, &x);
    assert!(e.global_relative.is_nan());
    assert!(e.joint_rms.iter().all(|r| *r > 0.0));
    let global = e.warnings.last().unwrap();
    assert_eq!(
        (global.code, global.joint),
        (WarningCode::ValidationTorqueZero, None)
    );
    // A held-out error beyond the limit is named with its number and the limit.
    let data = process_experiment(&model, &layout(), &record, &processing).unwrap();
    let doubled: Vec<f64> = x.iter().map(|v| -v).collect();
    let e = prediction_errors(&data, &doubled);
    assert!(
        (e.global_relative - 2.0).abs() < 1e-6,
        "{}",
        e.global_relative
    );
    assert_eq!(codes(&e.warnings), ["validation_error_high"]);
    assert_eq!(e.warnings[0].limit, 1.0);
    let loose = IdentifyLimits {
        max_validation_error: 3.0,
        ..IdentifyLimits::default()
    };
    assert!(
        prediction_errors_within(&data, &doubled, &loose)
            .warnings
            .is_empty()
    );
}

/// `record` with its stamps replaced by `time`.
fn restamped(record: &ExperimentRecord, time: Vec<f64>) -> ExperimentRecord {
    ExperimentRecord::new(time, record.q().to_vec())
        .unwrap()
        .with_torques(record.tau().unwrap().to_vec())
        .unwrap()
}

#[test]
fn epoch_time_stamps_are_uniform_and_jitter_is_named() {
    let model = Model::<f64, 6>::default_robot();
    let record = moving(&[0, 1, 2, 3, 4, 5], 600);
    let options = IdentificationOptions {
        processing: Processing {
            position_filter: Some((4, 20.0)),
            border: 20,
            ..Processing::default()
        },
        ..IdentificationOptions::default()
    };
    let from_zero = identify(
        &model,
        &layout(),
        &restamped(&record, record.time().to_vec()),
        &options,
    )
    .unwrap();
    // Unix epoch seconds: rounding of each stamp (~1e-7 s) exceeds 1e-6 of the period.
    let epoch: Vec<f64> = record.time().iter().map(|t| 1.7e9 + t).collect();
    assert!(
        epoch
            .windows(2)
            .any(|w| ((w[1] - w[0]) - 0.01).abs() > 1e-8)
    );
    let id = identify(
        &model,
        &layout(),
        &restamped(&record, epoch.clone()),
        &options,
    )
    .unwrap();
    // The same model, to what the stamps' resolution (a period known to ~1e-8) allows.
    for (a, b) in id.ols.values.iter().zip(&from_zero.ols.values) {
        assert!((a - b).abs() <= 1e-4 * b.abs().max(1.0), "{a} vs {b}");
    }
    // One stamp 1 % of a period late is real jitter, named by its sample.
    let mut jittered = epoch;
    jittered[417] += 1e-4;
    let e = identify(&model, &layout(), &restamped(&record, jittered), &options).unwrap_err();
    assert!(
        e.to_string()
            .starts_with("sample times is non-uniform: sample 417 is 9.99"),
        "{e}"
    );
}

#[test]
fn repeated_or_backward_time_names_the_sample() {
    let mut t: Vec<f64> = (0..10).map(|k| 1.7e9 + 0.001 * k as f64).collect();
    t[6] = t[5];
    let e = ExperimentRecord::new(t.clone(), signals(10)).unwrap_err();
    assert!(matches!(
        e,
        IdentifyError::TimeNotIncreasing { index: 6, .. }
    ));
    assert!(
        e.to_string()
            .ends_with("(sample 6 repeats the stamp of sample 5)"),
        "{e}"
    );
    t[6] = t[5] - 0.5;
    let e = ExperimentRecord::new(t, signals(10)).unwrap_err();
    assert!(e.to_string().contains("time goes back by 0.5"), "{e}");
}

#[test]
fn excitation_options_out_of_range_are_refused() {
    let limits = ExcitationLimits::paper();
    let mut rng = SplitMix64::new(1);
    for (options, words) in [
        (
            ExcitationOptions {
                step_bound: f64::NAN,
                ..ExcitationOptions::default()
            },
            "step bound [rad/s] is NaN, expected a finite positive number",
        ),
        (
            ExcitationOptions {
                fundamental: 1e-300,
                ..ExcitationOptions::default()
            },
            "fundamental frequency [rad/s] is 1e-300, expected a number in [1e-4, 1e4]",
        ),
        (
            ExcitationOptions {
                grid_points: usize::MAX / 2,
                ..ExcitationOptions::default()
            },
            "excitation limits on a grid of",
        ),
    ] {
        let e = random_feasible_coefficients(&limits, &options, &mut rng).unwrap_err();
        assert!(e.to_string().starts_with(words), "{e}");
    }
}

#[test]
fn a_design_with_an_infinite_condition_number_is_refused() {
    // A start at rest (every free coefficient zero) excites nothing: cond(W1) is infinite.
    let model = Model::<f64, 6>::default_robot();
    let layout = layout();
    let base = zerog_identify::structural_base_parameters(
        &model,
        &layout,
        50,
        1,
        zerog_identify::BaseParameterOptions::default(),
    )
    .unwrap();
    let options = ExcitationOptions {
        max_iterations: 0,
        ..ExcitationOptions::default()
    };
    let start = vec![0.0; 6 * (2 * options.harmonics - 2)];
    let e = zerog_identify::design_excitation(
        &model,
        &layout,
        &base,
        &ExcitationLimits::paper(),
        &start,
        &options,
    )
    .unwrap_err();
    assert!(matches!(e, IdentifyError::Uninformative { .. }), "{e}");
    assert!(
        e.to_string().starts_with("excitation design: cond(W1) inf"),
        "{e}"
    );
}
