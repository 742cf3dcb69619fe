//! Time per call of every dynamics algorithm on the KR210, UR5 and UR10, in f64 and f32, over
//! 64 random states (so branch predictors and caches see realistic variety).
//!
//! Run: `cargo bench --bench dynamics` (BENCHMARKS.md has the results and the machine).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{
    Model, Real, Regressor, Workspace, coriolis_matrix, forward_dynamics, gravity_torque,
    mass_matrix, regressor, rnea,
};

#[path = "robots.rs"]
mod robots;
use robots::robot;

const STATES: usize = 64;

struct States<T: Real> {
    q: Vec<SVector<T, 6>>,
    qd: Vec<SVector<T, 6>>,
    qdd: Vec<SVector<T, 6>>,
    tau: Vec<SVector<T, 6>>,
}

fn states<T: Real>() -> States<T> {
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        T::lit(lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64))
    };
    let mut vectors = |lo: f64, hi: f64| -> Vec<SVector<T, 6>> {
        (0..STATES)
            .map(|_| SVector::from_fn(|_, _| uniform(lo, hi)))
            .collect()
    };
    States {
        q: vectors(-3.0, 3.0),
        qd: vectors(-2.0, 2.0),
        qdd: vectors(-5.0, 5.0),
        tau: vectors(-100.0, 100.0),
    }
}

fn bench_robot<T: Real>(c: &mut Criterion, name: &str, scalar: &str) {
    let model: Model<T, 6> = robot(name).cast();
    let s = states::<T>();
    let mut ws = Workspace::new();
    let mut y = Regressor::default();
    let mut group = c.benchmark_group(format!("{name}/{scalar}"));
    let mut k = 0usize;
    let mut next = || {
        k = (k + 1) % STATES;
        k
    };
    group.bench_function("rnea", |b| {
        b.iter(|| {
            let i = next();
            black_box(rnea(
                &model,
                &mut ws,
                black_box(&s.q[i]),
                &s.qd[i],
                &s.qdd[i],
            ))
        })
    });
    group.bench_function("gravity", |b| {
        b.iter(|| black_box(gravity_torque(&model, &mut ws, black_box(&s.q[next()]))))
    });
    group.bench_function("mass_matrix", |b| {
        b.iter(|| black_box(mass_matrix(&model, black_box(&s.q[next()]))))
    });
    group.bench_function("coriolis", |b| {
        b.iter(|| {
            let i = next();
            black_box(coriolis_matrix(
                &model,
                &mut ws,
                black_box(&s.q[i]),
                &s.qd[i],
            ))
        })
    });
    group.bench_function("forward_dynamics", |b| {
        b.iter(|| {
            let i = next();
            black_box(
                forward_dynamics(&model, &mut ws, black_box(&s.q[i]), &s.qd[i], &s.tau[i]).ok(),
            )
        })
    });
    group.bench_function("regressor", |b| {
        b.iter(|| {
            let i = next();
            regressor(
                &model,
                &mut ws,
                black_box(&s.q[i]),
                &s.qd[i],
                &s.qdd[i],
                &mut y,
            );
            black_box(&y);
        })
    });
    group.finish();
}

fn all(c: &mut Criterion) {
    for name in ["kr210", "ur5", "ur10"] {
        bench_robot::<f64>(c, name, "f64");
        bench_robot::<f32>(c, name, "f32");
    }
}

criterion_group! {
    name = benches;
    config = Criterion::default().warm_up_time(std::time::Duration::from_millis(300)).measurement_time(std::time::Duration::from_secs(1)).sample_size(30);
    targets = all
}
criterion_main!(benches);
