//! Several experiments at once, the streamed processing (equal to the materialised one),
//! validation independent of the training options, and which measured signals are used.

use zerog_dynamics::Model;
use zerog_identify::{
    CompressedEquations, DriveTerms, ExperimentRecord, FourierTrajectory, IdentificationOptions,
    IdentifyError, IdentifyLimits, Motion, ParameterLayout, Processing, SimulationOptions,
    SplitMix64, central_differences, identify, identify_experiments, observation_matrix,
    process_experiment, simulate_experiment, validate_experiments,
};

fn model() -> Model<f64, 6> {
    let mut model = Model::<f64, 6>::default_robot();
    let mut p = model.parameters();
    for (i, link) in p.links.iter_mut().enumerate() {
        link[10] = [3.0, 3.0, 1.5, 0.3, 0.3, 0.1][i];
        link[11] = [40.0, 50.0, 30.0, 8.0, 6.0, 4.0][i];
        link[12] = [60.0, 70.0, 40.0, 10.0, 8.0, 5.0][i];
    }
    model.set_parameters(&p).unwrap();
    model
}

fn layout() -> ParameterLayout {
    ParameterLayout::new(6, DriveTerms::none()).unwrap()
}

fn record(seed: u64, samples: usize, noise: f64) -> ExperimentRecord {
    let mut rng = SplitMix64::new(seed);
    let w = 2.0 * std::f64::consts::PI / 4.0;
    let coefficient = |rng: &mut SplitMix64, l: usize| rng.uniform(-0.3, 0.3) / l as f64;
    let trajectory = FourierTrajectory {
        fundamental: w,
        a: (0..6)
            .map(|_| (1..=5).map(|l| coefficient(&mut rng, l)).collect())
            .collect(),
        b: (0..6)
            .map(|_| (1..=5).map(|l| coefficient(&mut rng, l)).collect())
            .collect(),
        offset: (0..6).map(|_| rng.uniform(-0.4, 0.4)).collect(),
    };
    let options = SimulationOptions {
        samples,
        torque_noise: vec![noise; 6],
        seed,
        ..SimulationOptions::default()
    };
    simulate_experiment(&model(), &trajectory, &options).unwrap()
}

/// A record without its measured velocities and accelerations.
fn positions_only(r: &ExperimentRecord) -> ExperimentRecord {
    ExperimentRecord::new(r.time().to_vec(), r.q().to_vec())
        .unwrap()
        .with_torques(r.tau().unwrap().to_vec())
        .unwrap()
}

fn assert_same_equations(a: &CompressedEquations, b: &CompressedEquations, what: &str) {
    assert_eq!(a.joint_rows(), b.joint_rows(), "{what}: rows");
    let mut rng = SplitMix64::new(9);
    for _ in 0..3 {
        let x: Vec<f64> = (0..a.parameters()).map(|_| rng.normal()).collect();
        let (ra, rb) = (a.joint_residual_norms(&x), b.joint_residual_norms(&x));
        for j in 0..ra.len() {
            // Both are backward-stable QRs of the same rows (to the filter margin's e^-40):
            // they agree to a small multiple of the rounding of the residual.
            assert!(
                (ra[j] - rb[j]).abs() <= 1e-10 * rb[j],
                "{what}, joint {j}: {} vs {}",
                ra[j],
                rb[j]
            );
        }
    }
}

#[test]
fn streamed_processing_equals_the_materialised_one_on_every_path() {
    let (model, layout) = (model(), layout());
    // Long enough for several decimation chunks (a core of eight margins is ~8 000 samples
    // at these settings), not a multiple of the chunk.
    let full = record(1, 26_013, 0.5);
    let bare = positions_only(&full);
    let cases = [
        (
            "no filter, measured qd and qdd",
            &full,
            Processing::default(),
        ),
        (
            "position filter, differences",
            &bare,
            Processing {
                position_filter: Some((4, 20.0)),
                border: 50,
                ..Processing::default()
            },
        ),
        (
            "decimation and row removal",
            &full,
            Processing {
                decimation: 10,
                velocity_threshold: Some(vec![0.05; 6]),
                ..Processing::default()
            },
        ),
        (
            "filter and decimation",
            &bare,
            Processing {
                position_filter: Some((4, 20.0)),
                border: 100,
                decimation: 7,
                ..Processing::default()
            },
        ),
    ];
    for (what, r, processing) in cases {
        let streamed = CompressedEquations::from_experiment(&model, &layout, r, &processing)
            .unwrap_or_else(|e| panic!("{what}: {e}"));
        let data = process_experiment(&model, &layout, r, &processing).unwrap();
        assert_same_equations(&streamed, &CompressedEquations::new(&data), what);
    }
}

#[test]
fn several_experiments_are_processed_each_on_its_own_and_stacked() {
    let (model, layout) = (model(), layout());
    let (a, b) = (record(2, 3000, 0.0), record(3, 2000, 0.0));
    let processing = Processing {
        position_filter: Some((4, 20.0)),
        border: 40,
        decimation: 4,
        ..Processing::default()
    };
    let options = IdentificationOptions {
        processing: processing.clone(),
        ..IdentificationOptions::default()
    };
    let (a, b) = (positions_only(&a), positions_only(&b));
    let together = identify_experiments(&model, &layout, &[&a, &b], &options).unwrap();
    let mut merged =
        CompressedEquations::from_experiment(&model, &layout, &a, &processing).unwrap();
    merged
        .merge(&CompressedEquations::from_experiment(&model, &layout, &b, &processing).unwrap())
        .unwrap();
    assert_same_equations(&together.equations, &merged, "two experiments");
    // Each file loses its own borders and difference ends, and is decimated from its own
    // first kept sample: (3000 − 2 − 80) / 4 and (2000 − 2 − 80) / 4, rounded up, per joint.
    assert_eq!(together.equations.joint_rows(), &[730 + 480; 6]);
    let one = identify(&model, &layout, &a, &options).unwrap();
    assert_eq!(one.equations.joint_rows(), &[730; 6]);
    // Noiseless data: the estimate predicts the torques of both to the filter's accuracy.
    assert!(
        together.ols.relative_residual < 1e-3,
        "{}",
        together.ols.relative_residual
    );
    // An empty list and a bad second experiment are named errors.
    let e = identify_experiments(&model, &layout, &[], &options).unwrap_err();
    assert!(matches!(e, IdentifyError::InvalidArgument { .. }), "{e}");
    let short = a.slice(0..50).unwrap();
    let e = identify_experiments(&model, &layout, &[&a, &short], &options).unwrap_err();
    assert!(e.to_string().contains("experiment 2"), "{e}");
}

#[test]
fn validation_uses_every_held_out_sample_whatever_the_training_options() {
    let (model, layout) = (model(), layout());
    let held_out = record(5, 3000, 0.3);
    let x = model.parameters().as_slice().to_vec();
    let limits = IdentifyLimits::default();
    let plain = Processing::default();
    let trained = Processing {
        decimation: 10,
        velocity_threshold: Some(vec![0.3; 6]),
        ..Processing::default()
    };
    let every = validate_experiments(
        &model,
        &layout,
        &[&held_out],
        &trained.for_validation(),
        &x,
        &limits,
    )
    .unwrap();
    let reference =
        validate_experiments(&model, &layout, &[&held_out], &plain, &x, &limits).unwrap();
    // The training's decimation and row removal do not change the default validation.
    assert_eq!(every, reference);
    let processed =
        validate_experiments(&model, &layout, &[&held_out], &trained, &x, &limits).unwrap();
    assert_ne!(every.joint_relative, processed.joint_relative);
    // The true parameters leave only the torque noise (σ = 0.3 N m) at every sample.
    for rms in &every.joint_rms {
        assert!((rms - 0.3).abs() < 0.3 * 0.1, "{rms}");
    }
    // Two held-out experiments pool their errors: the same as one when it is given twice.
    let twice = validate_experiments(
        &model,
        &layout,
        &[&held_out, &held_out],
        &plain,
        &x,
        &limits,
    )
    .unwrap();
    for (a, b) in twice.joint_relative.iter().zip(&reference.joint_relative) {
        assert!((a - b).abs() < 1e-12 * b, "{a} vs {b}");
    }
}

#[test]
fn measured_velocities_are_used_when_given_without_accelerations() {
    let (model, layout) = (model(), layout());
    let full = record(6, 1500, 0.0);
    let qd = full.qd().unwrap().to_vec();
    let with_qd = positions_only(&full).with_velocities(qd.clone()).unwrap();
    let data = process_experiment(&model, &layout, &with_qd, &Processing::default()).unwrap();
    // The measured q̇ itself, and q̈ its central difference, at samples 1..M−1.
    let time: Vec<f64> = full.time().iter().map(|t| t - full.time()[0]).collect();
    let m = full.len();
    let inner =
        |x: &[Vec<f64>]| -> Vec<Vec<f64>> { x.iter().map(|c| c[1..m - 1].to_vec()).collect() };
    let qdd: Vec<Vec<f64>> = qd.iter().map(|c| central_differences(&time, c).0).collect();
    let expected = observation_matrix(
        &model,
        &layout,
        Motion {
            q: &inner(full.q()),
            qd: &inner(&qd),
            qdd: &qdd,
        },
    )
    .unwrap();
    assert_eq!(data.w.nrows(), expected.nrows());
    let differs_from_positions_only = process_experiment(
        &model,
        &layout,
        &positions_only(&full),
        &Processing::default(),
    )
    .unwrap();
    let mut largest = 0.0_f64;
    let mut gap = 0.0_f64;
    for c in 0..expected.ncols() {
        for i in 0..expected.nrows() {
            largest = largest.max((data.w[(i, c)] - expected[(i, c)]).abs());
            gap = gap.max((data.w[(i, c)] - differs_from_positions_only.w[(i, c)]).abs());
        }
    }
    assert_eq!(largest, 0.0, "the measured qd is used as it is");
    assert!(
        gap > 0.0,
        "the result differs from ignoring the measured qd"
    );
}
