//! The real Stäubli TX40 log (tests/data/staubli_tx40, from FIGAROH, Apache-2.0): reproduce the
//! published reference base parameters (`reference_results/TX40_bp_5.csv`).
//!
//! The log is motor-side at 5 kHz; the processing is the one its README describes: joint
//! angles `q = R⁻¹ q_m` and torques `τ = Rᵀ τ_m` with the coupled wrist, the URDF's MDH offsets
//! on q2 and q3, a 4th-order zero-phase Butterworth at 100 Hz on the positions, central
//! differences, border trimming, parallel decimation to 50 Hz and the per-joint removal of
//! rows below `dq_lim`.
//!
//! The reference model writes the wrist coupling with the coupled drive's own-joint share
//! folded into joints 5 and 6 (their `Ia5, fv5` are `Ia5 + Iam6, fv5 + fvm6` here, as the drive
//! on `q5 + q6` acts with its full `s̈, ṡ` in both rows). Each reference expression is mapped to
//! a linear functional of this crate's parameters, checked to be identifiable from our base
//! parameters (in the row space of `π* = C p`), and evaluated from our estimate.

mod support;

use support::tx40 as real_logs;

use real_logs::{
    TX40_PERIOD, tx40_dir, tx40_drives, tx40_joint_record, tx40_layout, tx40_model, tx40_motor_log,
    tx40_processing,
};
use zerog_identify::{
    BaseParameterOptions, BaseParameters, CompressedEquations, ExperimentOptions,
    LeastSquaresEstimate, ParameterLayout, ordinary_least_squares, process_experiment,
    weighted_least_squares,
};
use zerog_identify::{ExperimentRecord, Processing, faer::Mat};

fn data_dir() -> std::path::PathBuf {
    tx40_dir()
}

/// The log made joint-side by its drives, described once in the experiment's options (the
/// clock is uniform: nothing is resampled).
fn tx40_record() -> ExperimentRecord {
    let options = ExperimentOptions {
        drives: Some(tx40_drives()),
        ..Default::default()
    };
    let (record, clock) = tx40_joint_record(tx40_motor_log(), &options);
    assert!(!clock.resampled, "{clock}");
    record
}

/// The README's processing at the log's 5 kHz (see `real_logs::tx40_processing`).
fn processing() -> Processing {
    tx40_processing(TX40_PERIOD)
}

/// One row of the reference file.
struct Reference {
    expression: String,
    ols: f64,
    ols_std_percent: f64,
}

fn references() -> Vec<Reference> {
    let text = std::fs::read_to_string(data_dir().join("reference_results/TX40_bp_5.csv")).unwrap();
    text.lines()
        .filter(|l| !l.trim().is_empty())
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            Reference {
                expression: f[0].to_string(),
                ols: f[1].parse().unwrap(),
                ols_std_percent: f[2].parse().unwrap(),
            }
        })
        .collect()
}

/// The functional of our parameters that a reference standard-parameter name stands for.
fn reference_name(name: &str, layout: &ParameterLayout) -> Vec<(usize, f64)> {
    let ours = |n: &str| layout.column(n).unwrap_or_else(|| panic!("no column {n}"));
    match name {
        // Folded wrist coupling (see the file comment).
        "Ia5" | "Ia6" | "fv5" | "fv6" => {
            let drive = if name.starts_with("Ia") {
                "Iam6"
            } else {
                "fvm6"
            };
            vec![(ours(name), 1.0), (ours(drive), 1.0)]
        }
        "fsm6" => vec![(ours("fcm6"), 1.0)],
        _ => {
            let renamed = name.strip_prefix("fs").map(|j| format!("fc{j}"));
            vec![(ours(renamed.as_deref().unwrap_or(name)), 1.0)]
        }
    }
}

/// Parses "Izz1 + 1.0*Ia1 - 0.05*m3" into a coefficient vector over our columns.
fn functional(expression: &str, layout: &ParameterLayout) -> Vec<f64> {
    let mut c = vec![0.0; layout.count()];
    let mut sign = 1.0;
    for token in expression.split_whitespace() {
        match token {
            "+" => sign = 1.0,
            "-" => sign = -1.0,
            term => {
                let (k, name) = match term.split_once('*') {
                    Some((k, name)) => (k.parse::<f64>().unwrap(), name),
                    None => (1.0, term),
                };
                for (col, w) in reference_name(name, layout) {
                    c[col] += sign * k * w;
                }
            }
        }
    }
    c
}

/// Value and standard deviation of the functional `c·p` from the base estimate, and how far
/// `c` is from the row space of `C` (relative; ~1e-10 means identifiable).
fn evaluate(c: &[f64], base: &BaseParameters, est: &LeastSquaresEstimate) -> (f64, f64, f64) {
    let coefficients = base.coefficients();
    let r = base.rank();
    // Solve Cᵀ α = c in the least-squares sense.
    let ct = Mat::from_fn(c.len(), r, |i, k| coefficients[(k, i)]);
    let rhs = Mat::from_fn(c.len(), 1, |i, _| c[i]);
    let alpha = {
        use zerog_identify::faer::linalg::solvers::SolveLstsq;
        ct.qr().solve_lstsq(rhs.as_ref())
    };
    let fitted: Vec<f64> = (0..c.len())
        .map(|i| (0..r).map(|k| ct[(i, k)] * alpha[(k, 0)]).sum())
        .collect();
    let norm = c.iter().map(|x| x * x).sum::<f64>().sqrt();
    let miss = fitted
        .iter()
        .zip(c)
        .map(|(a, b)| (a - b).powi(2))
        .sum::<f64>()
        .sqrt()
        / norm;
    let value = (0..r).map(|k| alpha[(k, 0)] * est.values[k]).sum();
    let variance: f64 = (0..r)
        .map(|i| {
            (0..r)
                .map(|k| alpha[(i, 0)] * est.covariance[(i, k)] * alpha[(k, 0)])
                .sum::<f64>()
        })
        .sum();
    (value, variance.max(0.0).sqrt(), miss)
}

fn is_friction_or_drive(expression: &str) -> bool {
    // The README's list: fv1–fv6, fs1–fs5, fvm6, fsm6. fs6 and Iam6 are left out: they are
    // noise-limited, not a modelling or processing difference. Measured (error vs reference,
    // README processing unless stated):
    // - Base: fs6 −5.5 % (our %σ 56, the reference's 56), Iam6 +32.8 % (ours 17 %σ, the
    //   reference's 48 %σ): Iam6 is 0.0102 ± 0.0018 here vs 0.0077 ± 0.0037, 0.7 of the
    //   reference's σ.
    // - Ia6 (hypothesis: collinear with Iam6): our Ia6 is −0.0013 ± 0.0029, but FIGAROH's own
    //   rank test (unpivoted QR in its column order, |R_kk| > 0.02) on these equations keeps
    //   Ia6 with |R_kk| = 499 (max 1683), so its 60 does not come from collinearity; its run
    //   had no Ia6 column. Leaving Ia6 out gives 60 base parameters, Iam6 +26.1 %, fs6
    //   −5.9 %; FIGAROH's column set without Ia6 (Ia6 = −Iam6 in ours) gives Iam6 +36.4 %,
    //   fs6 −2.8 % but Izz6 +94 %. No variant gives the reference's 48 %σ on Iam6.
    // - Position filter 25 / 50 / 100 Hz: fs6 +6.4 / +0.8 / −5.5 %, Iam6 +32.5 / +29.9 /
    //   +32.8 %. dq_lim6 0.05 / 0.1222 / 0.25 rad/s: fs6 −39 / −5.5 / +28 %, Iam6 +32.8 /
    //   +32.8 / +33.4 % (fv6 −3.1 % at 0.25). fs6 swings by tens of % with any detail.
    // - Coupling sign (Rq[5,4] = −N6): residual 0.0566 vs 0.0497, fs6 +658 %, fvm6 −279 %:
    //   the README's convention (the FIGAROH script's red_q[5,4] = red_tau[4,5] = N6) is right.
    let name = expression.split_whitespace().next().unwrap_or("");
    (name.starts_with("fv") || name.starts_with("fs")) && name != "fs6"
}

#[test]
fn reproduces_the_published_tx40_base_parameters() {
    let model = tx40_model();
    let layout = tx40_layout();
    let record = tx40_record();
    let data = process_experiment(&model, &layout, &record, &processing()).unwrap();
    let rows: Vec<usize> = data.joint_rows.iter().map(|r| r.len()).collect();
    println!("equations per joint after row removal: {rows:?}");
    let equations = CompressedEquations::new(&data);
    let combined = equations.combined(None);
    let n = layout.count();
    let base = BaseParameters::new(
        combined.as_ref().subcols(0, n),
        &layout,
        BaseParameterOptions::default(),
    )
    .unwrap();
    let ols = ordinary_least_squares(&equations, &base).unwrap();
    let wls = weighted_least_squares(&equations, &base).unwrap();
    println!(
        "{} base parameters, cond(W1) {:.1}, relative residual OLS {:.4}, WLS {:.4}",
        base.rank(),
        ols.condition_number,
        ols.relative_residual,
        wls.relative_residual
    );
    // Every reference parameter is identifiable from ours, and the well-identified ones agree.
    let mut worst_friction: f64 = 0.0;
    let mut worst_well: f64 = 0.0;
    let mut compared = (0, 0);
    for r in references() {
        let c = functional(&r.expression, &layout);
        let (value, sigma, miss) = evaluate(&c, &base, &ols);
        let name = r.expression.split_whitespace().next().unwrap();
        let error = 100.0 * (value - r.ols) / r.ols.abs();
        println!(
            "{name:>6}  ours {value:>10.5} ({:>7.2} %σ)  ref {:>10.5} ({:>7.2} %σ)  {error:>+8.2} %",
            100.0 * sigma / value.abs(),
            r.ols,
            r.ols_std_percent,
        );
        assert!(
            miss < 1e-6,
            "{}: not identifiable from our base ({miss:e})",
            r.expression
        );
        if is_friction_or_drive(&r.expression) {
            worst_friction = worst_friction.max(error.abs());
            compared.0 += 1;
            assert!(
                error.abs() < 3.0,
                "{name}: {error:+.2} % from the reference"
            );
        }
        if r.ols_std_percent < 5.0 {
            worst_well = worst_well.max(error.abs());
            compared.1 += 1;
            assert!(
                error.abs() < 5.0,
                "{name}: {error:+.2} % from the reference"
            );
        }
    }
    println!(
        "worst error: friction and drive {worst_friction:.2} % ({} compared), well-identified {worst_well:.2} % ({} compared)",
        compared.0, compared.1
    );
    assert_eq!(compared, (13, 19));
}

#[test]
fn physically_consistent_tx40_model() {
    use zerog_identify::{ConsistentOptions, physical_consistency, physically_consistent_estimate};
    let model = tx40_model();
    let layout = tx40_layout();
    let data = process_experiment(&model, &layout, &tx40_record(), &processing()).unwrap();
    let equations = CompressedEquations::new(&data);
    let combined = equations.combined(None);
    let base = BaseParameters::new(
        combined.as_ref().subcols(0, layout.count()),
        &layout,
        BaseParameterOptions::default(),
    )
    .unwrap();
    let ols = ordinary_least_squares(&equations, &base).unwrap();
    let start = std::time::Instant::now();
    let est =
        physically_consistent_estimate(&model, &equations, &ConsistentOptions::default()).unwrap();
    let elapsed = start.elapsed().as_secs_f64() * 1e3;
    let report = physical_consistency(&est.model, 10_000, 1);
    let friction: Vec<String> = ["fv1", "fc1", "fv2", "fc2", "fvm6", "fcm6"]
        .iter()
        .map(|n| format!("{n} {:.3}", est.parameters[layout.column(n).unwrap()]))
        .collect();
    println!(
        "consistent TX40: {} Newton steps, {elapsed:.1} ms, relative residual {:.5} (OLS {:.5}), min M eigenvalue {:.3e}, {friction:?}",
        est.newton_steps,
        est.relative_residual,
        ols.relative_residual,
        report.smallest_mass_matrix_eigenvalue
    );
    assert!(report.is_consistent(0.0), "{report:?}");
    // The OLS estimate is not physical (negative Izz4 + Iyy5 among others); forcing
    // consistency costs fit: here 0.4 % of the residual, bounded at 1 %.
    assert!(est.relative_residual >= ols.relative_residual * (1.0 - 1e-9));
    assert!(est.relative_residual <= 1.01 * ols.relative_residual);
}
