//! Hard cases for the physically consistent estimate: real or realistic logs on which it must
//! converge (status `Converged`, the gap certified below the default tolerance) to a model that
//! is physically consistent and fits within a stated margin of OLS.
//!
//! The cases are a list ([`CASES`]): a name and a function that builds the prior and the
//! compressed equations, so variants (other clocks, split files, current logs) are one entry
//! each. `cargo test --release -p zerog-identify --test hard_cases -- --nocapture` prints the
//! table (rank, cond, residuals, iterations, time).
//!
//! The margin: the constrained fit cannot beat OLS (it minimises the same residual over a
//! subset) and, when the data come from a consistent truth, cannot be worse than the truth's
//! own residual plus the prior's pull (the truth is feasible). For the simulated cases that
//! second bound is asserted, and it is what makes a margin over OLS meaningful: the truth's
//! residual exceeds OLS's by the noise and unmodelled torque OLS fits into the rank-r column
//! space (about r/M of it for white noise, far more for the Stribeck hump, which OLS absorbs
//! into non-physical inertias and friction). Over all cases the consistent residual is held
//! within `MARGIN` = 20 % of OLS's: measured, the real log's constraints cost 0.4 %, the
//! simulated ones 3 % to 17 %, each below its truth's excess over OLS (21 % to 72 %), which is
//! the bound that holds by construction (BENCHMARKS.md, "Hard cases").

mod support;

use std::time::Instant;

use zerog_dynamics::Model;
use zerog_identify::{
    CompressedEquations, ConsistentOptions, ExperimentOptions, ExperimentRecord,
    IdentificationOptions, SolverStatus, identify, identify_experiments, physical_consistency,
    physically_consistent_estimate,
};

use support::{panda, tx40};

/// How much worse than OLS the consistent residual may be (see the file comment).
const MARGIN: f64 = 0.2;

/// What a case gives the estimate.
struct Built<const N: usize> {
    prior: Model<f64, N>,
    equations: CompressedEquations,
    rank: usize,
    condition: f64,
    ols_residual: f64,
    /// The full parameter vector the torques came from, for simulated cases.
    truth: Option<Vec<f64>>,
    options: ConsistentOptions,
    /// The case is meant to leave directions poorly excited (cond ≥ 2000, checked).
    poorly_excited: bool,
}

/// One row of the table, and what failed.
struct Row {
    name: &'static str,
    joints: usize,
    rank: usize,
    condition: f64,
    ols_residual: f64,
    consistent_residual: f64,
    truth_residual: Option<f64>,
    status: SolverStatus,
    steps: usize,
    gap: f64,
    milliseconds: f64,
    failures: Vec<String>,
}

struct Case {
    name: &'static str,
    run: fn(&'static str) -> Row,
}

const CASES: &[Case] = &[
    Case {
        name: "tx40_real_offsets_coupled_wrist",
        run: |name| evaluate(name, tx40_real()),
    },
    Case {
        name: "tx40_jittered_clock_500hz",
        run: |name| evaluate(name, tx40_jittered_clock()),
    },
    Case {
        name: "tx40_three_files",
        run: |name| evaluate(name, tx40_three_files()),
    },
    Case {
        name: "tx40_motor_currents",
        run: |name| evaluate(name, tx40_currents()),
    },
    Case {
        name: "panda_offsets_stribeck",
        run: |name| evaluate(name, panda_case(panda_well_excited(), urdf_prior(), 1e-6)),
    },
    Case {
        name: "panda_offsets_stribeck_poorly_excited",
        run: |name| evaluate(name, panda_case(panda_poorly_excited(), urdf_prior(), 1e-6)),
    },
    Case {
        name: "panda_poorly_excited_wrong_prior",
        run: |name| {
            evaluate(
                name,
                panda_case(panda_poorly_excited(), wrong_prior(), 1e-6),
            )
        },
    },
    Case {
        name: "panda_poorly_excited_strong_prior",
        run: |name| evaluate(name, panda_case(panda_poorly_excited(), urdf_prior(), 1e-2)),
    },
];

fn tx40_real() -> Built<6> {
    tx40_case(&[&tx40::tx40_record()], tx40::TX40_PERIOD)
}

/// A 500 Hz logger's clock on the 5 kHz log (every 10th sample, ±20 % jitter, 3 % of the
/// samples dropped), resampled when the experiment is built.
fn tx40_jittered_clock() -> Built<6> {
    let logged = tx40::jitter_clock(&tx40::tx40_motor_log(), 10, 0.2, 0.03, 5);
    let options = ExperimentOptions {
        drives: Some(tx40::tx40_drives()),
        ..Default::default()
    };
    let (record, clock) = tx40::tx40_joint_record(logged, &options);
    assert!(clock.resampled);
    tx40_case(&[&record], clock.period)
}

/// The log as three files of 3 s, each processed on its own.
fn tx40_three_files() -> Built<6> {
    let whole = tx40::tx40_record();
    let third = whole.len() / 3;
    let files: Vec<ExperimentRecord> = (0..3)
        .map(|k| tx40::part(&whole, k * third, (k + 1) * third))
        .collect();
    let refs: Vec<&ExperimentRecord> = files.iter().collect();
    tx40_case(&refs, tx40::TX40_PERIOD)
}

/// Motor currents (made-up torque constants) instead of motor torques, converted by the
/// drives' torque constants.
fn tx40_currents() -> Built<6> {
    const TORQUE_CONSTANTS: [f64; 6] = [0.46, 0.46, 0.33, 0.21, 0.19, 0.12];
    let currents = tx40::to_currents(&tx40::tx40_motor_log(), &TORQUE_CONSTANTS);
    let options = ExperimentOptions {
        drives: Some(
            tx40::tx40_drives()
                .with_torque_constants(&TORQUE_CONSTANTS)
                .unwrap(),
        ),
        ..Default::default()
    };
    let (record, _) = tx40::tx40_joint_record(currents, &options);
    tx40_case(&[&record], tx40::TX40_PERIOD)
}

fn tx40_case(records: &[&ExperimentRecord], period: f64) -> Built<6> {
    let model = tx40::tx40_model();
    let layout = tx40::tx40_layout();
    let options = IdentificationOptions {
        processing: tx40::tx40_processing(period),
        check_excitation: false,
        ..Default::default()
    };
    let equations = identify_experiments(&model, &layout, records, &options)
        .unwrap()
        .equations;
    let combined = equations.combined(None);
    let base = zerog_identify::BaseParameters::new(
        combined.as_ref().subcols(0, layout.count()),
        &layout,
        Default::default(),
    )
    .unwrap();
    let ols = zerog_identify::ordinary_least_squares(&equations, &base).unwrap();
    Built {
        prior: model,
        equations,
        rank: base.rank(),
        condition: ols.condition_number,
        ols_residual: ols.relative_residual,
        truth: None,
        options: ConsistentOptions::default(),
        poorly_excited: false,
    }
}

/// Stribeck humps (static minus Coulomb friction) of 0.5 to 3 N m below about 0.08 rad/s.
fn stribeck() -> ([f64; 7], f64) {
    ([2.5, 3.0, 2.0, 2.0, 0.8, 0.6, 0.5], 0.08)
}

/// Torque noise [N m], about 1 % of each joint's torque.
const NOISE: [f64; 7] = [0.4, 0.6, 0.3, 0.3, 0.08, 0.06, 0.04];

fn panda_well_excited() -> panda::Experiment {
    panda::Experiment {
        amplitude: [1.2, 0.8, 1.2, 0.9, 1.5, 1.0, 1.5],
        stribeck: stribeck(),
        noise: NOISE,
        samples: 3000,
        seed: 11,
    }
}

/// The wrist barely moves: its inertias are seen through small accelerations only.
fn panda_poorly_excited() -> panda::Experiment {
    panda::Experiment {
        amplitude: [1.0, 0.5, 0.8, 0.4, 0.03, 0.025, 0.03],
        stribeck: stribeck(),
        noise: NOISE,
        samples: 3000,
        seed: 12,
    }
}

fn urdf_prior() -> Model<f64, 7> {
    panda::urdf_model()
}

/// A CAD model that is wrong: masses and inertias 40 % high, first moments 30 % low.
fn wrong_prior() -> Model<f64, 7> {
    let mut model = panda::urdf_model();
    let mut p = model.parameters();
    for (k, v) in p.as_mut_slice().iter_mut().enumerate() {
        match k % 13 {
            0 | 4..=9 => *v *= 1.4,
            1..=3 => *v *= 0.7,
            _ => {}
        }
    }
    model.set_parameters(&p).unwrap();
    model
}

fn panda_case(experiment: panda::Experiment, prior: Model<f64, 7>, prior_weight: f64) -> Built<7> {
    let layout = panda::layout();
    let poorly_excited = experiment.amplitude[4] < 0.5;
    let id = identify(
        &prior,
        &layout,
        &panda::record(&experiment),
        &IdentificationOptions::default(),
    )
    .unwrap();
    Built {
        prior,
        rank: id.base.rank(),
        condition: id.ols.condition_number,
        ols_residual: id.ols.relative_residual,
        equations: id.equations,
        truth: Some(panda::truth_vector()),
        options: ConsistentOptions {
            prior_weight,
            ..ConsistentOptions::default()
        },
        poorly_excited,
    }
}

fn evaluate<const N: usize>(name: &'static str, built: Built<N>) -> Row {
    let start = Instant::now();
    let est = physically_consistent_estimate(&built.prior, &built.equations, &built.options);
    let milliseconds = start.elapsed().as_secs_f64() * 1e3;
    let est = match est {
        Ok(est) => est,
        Err(e) => panic!("{name}: {e}"),
    };
    let norm = built
        .equations
        .joint_torque_norms()
        .iter()
        .map(|t| t * t)
        .sum::<f64>()
        .sqrt();
    let relative = |x: &[f64]| {
        built
            .equations
            .joint_residual_norms(x)
            .iter()
            .map(|r| r * r)
            .sum::<f64>()
            .sqrt()
            / norm
    };
    let truth_residual = built.truth.as_deref().map(relative);
    let mut failures = Vec::new();
    if est.status != SolverStatus::Converged {
        failures.push(format!("status {:?}", est.status));
    }
    if est.relative_gap > built.options.relative_gap {
        failures.push(format!("gap {:.2e}", est.relative_gap));
    }
    let report = physical_consistency(&est.model, 2_000, 1);
    if !report.is_consistent(0.0) {
        failures.push(format!("not consistent: {report:?}"));
    }
    let (ols, ours) = (built.ols_residual, est.relative_residual);
    if ours < ols * (1.0 - 1e-9) {
        failures.push(format!("residual {ours:.6} below OLS {ols:.6}"));
    }
    if built.poorly_excited && built.condition < 2_000.0 {
        failures.push(format!("cond {:.0} below 2000", built.condition));
    }
    if ours > ols * (1.0 + MARGIN) {
        failures.push(format!("residual {ours:.6} beyond OLS {ols:.6} + {MARGIN}"));
    }
    // The truth is feasible: the consistent objective is at most the truth's, whose prior
    // part is at most λ‖s (x_truth − x_prior)‖², a few 1e-4 of the residual here; 1e-3 holds it.
    if let Some(truth) = truth_residual
        && ours > truth * (1.0 + 1e-3)
    {
        failures.push(format!("residual {ours:.6} above the truth's {truth:.6}"));
    }
    Row {
        name,
        joints: N,
        rank: built.rank,
        condition: built.condition,
        ols_residual: ols,
        consistent_residual: ours,
        truth_residual,
        status: est.status,
        steps: est.newton_steps,
        gap: est.relative_gap,
        milliseconds,
        failures,
    }
}

#[test]
fn the_consistent_estimate_converges_on_every_hard_case() {
    let rows: Vec<Row> = CASES.iter().map(|c| (c.run)(c.name)).collect();
    println!(
        "\n{:<38} {:>2} {:>4} {:>8} {:>9} {:>10} {:>9} {:>10} {:>5} {:>9} {:>8}",
        "case",
        "n",
        "rank",
        "cond",
        "OLS res",
        "consistent",
        "truth",
        "status",
        "steps",
        "gap",
        "ms"
    );
    for r in &rows {
        println!(
            "{:<38} {:>2} {:>4} {:>8.0} {:>9.5} {:>10.5} {:>9} {:>10} {:>5} {:>9.1e} {:>8.1}",
            r.name,
            r.joints,
            r.rank,
            r.condition,
            r.ols_residual,
            r.consistent_residual,
            r.truth_residual
                .map_or("-".to_string(), |t| format!("{t:.5}")),
            r.status.name(),
            r.steps,
            r.gap,
            r.milliseconds
        );
    }
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.failures.is_empty())
        .map(|r| format!("{}: {}", r.name, r.failures.join("; ")))
        .collect();
    assert!(failed.is_empty(), "{failed:#?}");
}

#[test]
fn an_iteration_limit_returns_a_consistent_model_and_says_so() {
    let built = panda_case(panda_poorly_excited(), wrong_prior(), 1e-6);
    let options = ConsistentOptions {
        max_newton_steps: 3,
        ..built.options
    };
    let est = physically_consistent_estimate(&built.prior, &built.equations, &options).unwrap();
    assert_eq!(est.status, SolverStatus::IterationLimit);
    assert_eq!(est.newton_steps, 3);
    assert!(est.relative_gap > options.relative_gap);
    assert!(physical_consistency(&est.model, 500, 2).is_consistent(0.0));
}

#[test]
fn the_model_predicts_the_torques_of_the_parameters_offsets_included() {
    use zerog_dynamics::nalgebra::SVector;
    use zerog_dynamics::{Workspace, inverse_dynamics};
    use zerog_identify::{Motion, observation_matrix};
    let built = panda_case(panda_well_excited(), urdf_prior(), 1e-6);
    let est =
        physically_consistent_estimate(&built.prior, &built.equations, &built.options).unwrap();
    assert!(est.not_in_model.is_empty());
    let offsets = &est.parameters[13 * 7..];
    assert_eq!(est.model.torque_offsets().as_slice(), offsets);
    assert!(offsets.iter().any(|o| o.abs() > 0.1), "{offsets:?}");
    // W x against the model's inverse dynamics at a few states.
    let record = panda::record(&panda_well_excited());
    let (q, qd, qdd) = (record.q(), record.qd().unwrap(), record.qdd().unwrap());
    let pick =
        |s: &[Vec<f64>], k: usize| -> Vec<Vec<f64>> { s.iter().map(|j| vec![j[k]]).collect() };
    let mut ws = Workspace::new();
    for k in [0, 777, 2999] {
        let (qk, qdk, qddk) = (pick(q, k), pick(qd, k), pick(qdd, k));
        let motion = Motion {
            q: &qk,
            qd: &qdk,
            qdd: &qddk,
        };
        let w = observation_matrix(&est.model, &panda::layout(), motion).unwrap();
        let v = |s: &[Vec<f64>]| SVector::<f64, 7>::from_fn(|j, _| s[j][0]);
        let tau = inverse_dynamics(&est.model, &mut ws, &v(&qk), &v(&qdk), &v(&qddk));
        for j in 0..7 {
            let predicted: f64 = (0..w.ncols()).map(|c| w[(j, c)] * est.parameters[c]).sum();
            assert!(
                (predicted - tau[j]).abs() < 1e-9 * (1.0 + tau[j].abs()),
                "sample {k} joint {j}: W x {predicted} vs inverse dynamics {}",
                tau[j]
            );
        }
    }
}
