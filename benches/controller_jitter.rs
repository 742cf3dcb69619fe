//! Step-time distribution of the controllers over 1e6 consecutive servo steps each (KR210,
//! Fourier reference, RNEA feedforward, a new random measured state every step): p50, p99,
//! p99.9 and max, next to the timer's own floor (back-to-back `Instant::now()` differences),
//! which every sample includes once.
//!
//! Run: `cargo bench --bench controller_jitter` (BENCHMARKS.md has the results).

use std::hint::black_box;
use std::time::Instant;

use zerog::controllers::{
    CascadeGains, CascadeLaw, ComputedTorqueGains, ComputedTorqueLaw, ControlLaw, Controller,
    FaultTorque, FourierTrajectory, GravityMode, PdGains, PdPlusLaw, SafetyConfig, SwitchingGains,
    VariableStructureLaw,
};
use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{Model, Real};

const STEPS: usize = 1_000_000;
/// Random states cycled through (more than fit a branch predictor's history).
const STATES: usize = 4096;

struct Percentiles {
    p50: f64,
    p99: f64,
    p999: f64,
    max: f64,
}

fn percentiles(samples: &mut [u64]) -> Percentiles {
    samples.sort_unstable();
    let at = |p: f64| samples[((samples.len() - 1) as f64 * p).round() as usize] as f64;
    Percentiles {
        p50: at(0.5),
        p99: at(0.99),
        p999: at(0.999),
        max: *samples.last().unwrap() as f64,
    }
}

fn print(name: &str, p: &Percentiles) {
    println!(
        "{name:28} p50 {:8.0} ns  p99 {:8.0} ns  p99.9 {:8.0} ns  max {:10.0} ns",
        p.p50, p.p99, p.p999, p.max
    );
}

fn timer_floor(samples: &mut [u64]) -> Percentiles {
    for s in samples.iter_mut() {
        let a = Instant::now();
        let b = Instant::now();
        *s = (b - a).as_nanos() as u64;
    }
    percentiles(samples)
}

fn jitter<T: Real, L: ControlLaw<T, 6>>(name: &str, law: L, samples: &mut [u64]) {
    let model = Model::<f64, 6>::default_robot().cast::<T>();
    let mut seed = 0x2545_F491_4F6C_DD1Du64;
    let mut u = move |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        T::lit(lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64))
    };
    let mut coefficients = || [[T::zero(); 5]; 6].map(|row| row.map(|_| u(-0.1, 0.1)));
    let (a, b) = (coefficients(), coefficients());
    let reference = FourierTrajectory::new(T::lit(0.5), SVector::zeros(), a, b).unwrap();
    let states: Vec<(SVector<T, 6>, SVector<T, 6>)> = (0..STATES)
        .map(|_| {
            (
                SVector::from_fn(|_, _| u(-2.0, 2.0)),
                SVector::from_fn(|_, _| u(-2.0, 2.0)),
            )
        })
        .collect();
    let safety = SafetyConfig {
        torque_limit: SVector::repeat(T::lit(2e4)),
        torque_rate_limit: Some(SVector::repeat(T::lit(1e7))),
        fault_torque: FaultTorque::HoldLast,
    };
    let mut controller =
        Controller::new(&model, GravityMode::Ground, reference, law, &safety).unwrap();
    let period = T::lit(1e-3);
    for (k, s) in samples.iter_mut().enumerate() {
        let (q, qd) = &states[k % STATES];
        let start = Instant::now();
        black_box(controller.step(black_box(period), black_box(q), black_box(qd)));
        *s = start.elapsed().as_nanos() as u64;
    }
    print(name, &percentiles(samples));
}

fn laws<T: Real>(scalar: &str, samples: &mut [u64]) {
    let inertia = SVector::<f64, 6>::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]).map(T::lit);
    let (w, z) = (T::lit(30.0), T::one());
    let pd = PdGains::for_bandwidth(&inertia, w, z).unwrap();
    let bound = SVector::<f64, 6>::from([700.0, 400.0, 300.0, 70.0, 60.0, 40.0]).map(T::lit);
    let switching =
        SwitchingGains::for_bound(&bound, T::lit(1.2), &inertia, T::lit(1e-3), T::zero()).unwrap();
    let cascade = CascadeGains::for_bandwidth(&inertia, w, z, T::lit(0.1), T::lit(2e-3)).unwrap();
    let ct = ComputedTorqueGains::for_bandwidth(w, z).unwrap();
    let vs = VariableStructureLaw::new(pd, switching).unwrap();
    jitter(&format!("{scalar} vs"), vs, samples);
    jitter(
        &format!("{scalar} pd_plus"),
        PdPlusLaw::new(pd).unwrap(),
        samples,
    );
    jitter(
        &format!("{scalar} cascade"),
        CascadeLaw::new(&cascade).unwrap(),
        samples,
    );
    jitter(
        &format!("{scalar} computed_torque"),
        ComputedTorqueLaw::new(ct).unwrap(),
        samples,
    );
}

fn main() {
    // `cargo test --benches` runs bench targets with `--test`-like flags: keep that fast.
    let quick = std::env::args().all(|a| a != "--bench");
    let mut samples = vec![0u64; if quick { 10_000 } else { STEPS }];
    println!("{} steps per controller, KR210, 1 ms period", samples.len());
    print("timer floor (now→now)", &timer_floor(&mut samples));
    laws::<f64>("f64", &mut samples);
    laws::<f32>("f32", &mut samples);
    print("timer floor (now→now), again", &timer_floor(&mut samples));
}
