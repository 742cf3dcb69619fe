//! Every user error gives a typed error that says what was wrong and where.

use zerog_dynamics::Model;
use zerog_identify::{
    CsvColumns, CsvTable, DriveTerms, ExcitationLimits, ExcitationOptions, ExperimentRecord,
    FourierTrajectory, IdentificationOptions, IdentifyError, ParameterLayout, Processing,
    SimulationOptions, SplitMix64, identify, random_feasible_coefficients, simulate_experiment,
    uniform_time,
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
