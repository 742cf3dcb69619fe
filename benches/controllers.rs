//! Time per servo step of every controller on the KR210 (6 joints), f64 and f32: the full
//! step (input checks, clock, Fourier reference, RNEA feedforward or computed torque, law,
//! saturation and rate limit) over 64 random measured states.
//!
//! Run: `cargo bench --bench controllers` (BENCHMARKS.md has results and machine).

use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use zerog::controllers::{
    CascadeGains, ComputedTorqueGains, ControlLaw, Controller, FaultTorque, FourierTrajectory,
    GravityMode, PdGains, SafetyConfig, SwitchingGains,
};
use zerog::controllers::{CascadeLaw, ComputedTorqueLaw, PdPlusLaw, VariableStructureLaw};
use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{Model, Real};

const STATES: usize = 64;

/// Deterministic uniform numbers in `[lo, hi)` (xorshift64).
fn uniform_stream() -> impl FnMut(f64, f64) -> f64 {
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    move |lo, hi| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    }
}

/// Measured (q, q̇) pairs.
type States<T> = Vec<(SVector<T, 6>, SVector<T, 6>)>;

/// A 5-harmonic Fourier trajectory and 64 random (q, q̇).
fn workload<T: Real>() -> (FourierTrajectory<T, 6, 5>, States<T>) {
    let mut u = uniform_stream();
    let mut coefficients = || [[0.0; 5]; 6].map(|row: [f64; 5]| row.map(|_| T::lit(u(-0.1, 0.1))));
    let (a, b) = (coefficients(), coefficients());
    let reference = FourierTrajectory::new(T::lit(0.5), SVector::zeros(), a, b).unwrap();
    let mut u = uniform_stream();
    let states = (0..STATES)
        .map(|_| {
            let q = SVector::from_fn(|_, _| T::lit(u(-2.0, 2.0)));
            let qd = SVector::from_fn(|_, _| T::lit(u(-2.0, 2.0)));
            (q, qd)
        })
        .collect();
    (reference, states)
}

fn bench_law<T: Real, L: ControlLaw<T, 6>>(
    group: &mut criterion::BenchmarkGroup<'_, criterion::measurement::WallTime>,
    name: &str,
    law: L,
) {
    let model = Model::<f64, 6>::default_robot().cast::<T>();
    let (reference, states) = workload::<T>();
    let safety = SafetyConfig {
        torque_limit: SVector::repeat(T::lit(2e4)),
        torque_rate_limit: Some(SVector::repeat(T::lit(1e7))),
        fault_torque: FaultTorque::HoldLast,
    };
    let mut controller =
        Controller::new(&model, GravityMode::Ground, reference, law, &safety).unwrap();
    let period = T::lit(1e-3);
    let mut k = 0;
    group.bench_function(name, |b| {
        b.iter(|| {
            k = (k + 1) % STATES;
            let (q, qd) = &states[k];
            black_box(controller.step(black_box(period), black_box(q), black_box(qd)))
        })
    });
}

fn bench_scalar<T: Real>(c: &mut Criterion, scalar: &str) {
    let inertia = SVector::<f64, 6>::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]).map(T::lit);
    let (w, z) = (T::lit(30.0), T::one());
    let pd = PdGains::for_bandwidth(&inertia, w, z).unwrap();
    let bound = SVector::<f64, 6>::from([700.0, 400.0, 300.0, 70.0, 60.0, 40.0]).map(T::lit);
    let switching = |layer: f64| {
        SwitchingGains::for_bound(&bound, T::lit(1.2), &inertia, T::lit(1e-3), T::lit(layer))
            .unwrap()
    };
    let cascade = CascadeGains::for_bandwidth(&inertia, w, z, T::lit(0.1), T::lit(2e-3)).unwrap();
    let ct = ComputedTorqueGains::for_bandwidth(w, z).unwrap();
    let mut group = c.benchmark_group(format!("kr210/{scalar}"));
    bench_law(&mut group, "pd_plus", PdPlusLaw::new(pd).unwrap());
    bench_law(
        &mut group,
        "vs",
        VariableStructureLaw::new(pd, switching(0.0)).unwrap(),
    );
    bench_law(
        &mut group,
        "vs_layer",
        VariableStructureLaw::new(pd, switching(3.0)).unwrap(),
    );
    bench_law(&mut group, "cascade", CascadeLaw::new(&cascade).unwrap());
    bench_law(
        &mut group,
        "computed_torque",
        ComputedTorqueLaw::new(ct).unwrap(),
    );
    group.finish();
}

fn all(c: &mut Criterion) {
    bench_scalar::<f64>(c, "f64");
    bench_scalar::<f32>(c, "f32");
}

criterion_group! {
    name = benches;
    config = Criterion::default()
        .warm_up_time(std::time::Duration::from_millis(300))
        .measurement_time(std::time::Duration::from_secs(1))
        .sample_size(30);
    targets = all
}
criterion_main!(benches);
