//! A tour of zerog's dynamics on the embedded default robot (the KUKA KR 210 L150): the model,
//! its dynamics at a sample state, and how long each algorithm takes here, in f64 and f32.
//!
//! Run: `cargo run --release --example tour`

use std::hint::black_box;
use std::time::Instant;

use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{
    DEFAULT_ROBOT_NAME, Model, Real, Regressor, Workspace, coriolis_matrix,
    default_robot_description, forward_dynamics, gravity_torque, inverse_dynamics, mass_matrix,
    regressor, rnea,
};

/// Median ns per call over 9 batches of `calls` calls.
fn median_ns(calls: usize, mut f: impl FnMut(usize)) -> f64 {
    let mut samples: Vec<f64> = (0..9)
        .map(|_| {
            let t = Instant::now();
            for i in 0..calls {
                f(i);
            }
            t.elapsed().as_secs_f64() * 1e9 / calls as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[4]
}

fn timings<T: Real>(model: &Model<T, 6>) -> [f64; 6] {
    let states: Vec<SVector<T, 6>> = (0..64)
        .map(|k| SVector::from_fn(|i, _| T::lit(((k * 7 + i * 3) % 11) as f64 * 0.3 - 1.5)))
        .collect();
    let s = |i: usize| &states[i % states.len()];
    let mut ws = Workspace::new();
    let mut y = Regressor::default();
    let n = 20_000;
    [
        median_ns(n, |i| {
            black_box(rnea(model, &mut ws, s(i), s(i + 1), s(i + 2)));
        }),
        median_ns(n, |i| {
            black_box(gravity_torque(model, &mut ws, s(i)));
        }),
        median_ns(n, |i| {
            black_box(mass_matrix(model, s(i)));
        }),
        median_ns(n, |i| {
            black_box(coriolis_matrix(model, &mut ws, s(i), s(i + 1)));
        }),
        median_ns(n, |i| {
            black_box(forward_dynamics(model, &mut ws, s(i), s(i + 1), s(i + 2)).ok());
        }),
        median_ns(n, |i| {
            regressor(model, &mut ws, s(i), s(i + 1), s(i + 2), &mut y);
            black_box(&y);
        }),
    ]
}

fn print_vector(label: &str, v: &SVector<f64, 6>, unit: &str) {
    let cells: Vec<String> = v.iter().map(|x| format!("{x:>10.2}")).collect();
    println!("  {label:<28} [{}] {unit}", cells.join(""));
}

fn main() {
    let description = default_robot_description();
    let model = Model::<f64, 6>::default_robot();
    println!(
        "zerog {} on the embedded {DEFAULT_ROBOT_NAME} ({} joints, base {:?}, tip {:?})\n",
        env!("CARGO_PKG_VERSION"),
        description.dof(),
        description.base,
        description.tip
    );
    print!("{model}");
    for w in &description.warnings {
        println!("  note: {w}");
    }

    let q = SVector::<f64, 6>::from([0.0, 0.5, -0.5, 0.0, 0.5, 0.0]);
    let qd = SVector::<f64, 6>::from([0.3, -0.2, 0.4, 0.6, -0.5, 0.8]);
    let qdd = SVector::<f64, 6>::from([1.0, -0.5, 0.8, 1.5, -1.0, 2.0]);
    let mut ws = Workspace::new();
    println!(
        "\nAt q = {:?} rad, q̇ = {:?} rad/s, q̈ = {:?} rad/s²:",
        q.as_slice(),
        qd.as_slice(),
        qdd.as_slice()
    );
    print_vector(
        "gravity torque G(q)",
        &gravity_torque(&model, &mut ws, &q),
        "N m",
    );
    print_vector(
        "inverse dynamics (eq. 1)",
        &inverse_dynamics(&model, &mut ws, &q, &qd, &qdd),
        "N m",
    );
    let m = mass_matrix(&model, &q);
    let eig = m.symmetric_eigenvalues();
    println!(
        "  mass matrix: diagonal {:.1?} kg m², condition number {:.0}",
        m.diagonal().as_slice(),
        eig.max() / eig.min()
    );
    let c = coriolis_matrix(&model, &mut ws, &q, &qd);
    print_vector("Coriolis C(q, q̇) q̇", &(c * qd), "N m");
    let tau = gravity_torque(&model, &mut ws, &q);
    print_vector(
        "q̈ holding G(q) while moving",
        &forward_dynamics(&model, &mut ws, &q, &qd, &tau).unwrap(),
        "rad/s²",
    );

    let names = [
        "RNEA",
        "gravity",
        "mass matrix",
        "Coriolis matrix",
        "forward dynamics",
        "regressor (6×78)",
    ];
    let t64 = timings(&model);
    let t32 = timings(&model.cast::<f32>());
    println!(
        "\nTime per call on this machine (median of 9 × 20 000 calls; BENCHMARKS.md has the peer comparison):"
    );
    println!("  {:<18} {:>9} {:>9}", "algorithm", "f64 [ns]", "f32 [ns]");
    for i in 0..6 {
        println!("  {:<18} {:>9.0} {:>9.0}", names[i], t64[i], t32[i]);
    }
}
