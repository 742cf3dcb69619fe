//! The instruction-count probe: builds one controller on the KR210 and runs
//! [`measured_step`] on `count` random states and trajectory times, for
//! `valgrind --tool=callgrind --toggle-collect=*measured_step* --dump-after=*measured_step*`
//! to count each call's instructions (tests/instruction_count.rs does that).
//!
//! Usage: `step_probe <pd_plus|vs|vs_layer|cascade|computed_torque> <seed> <count> [f32]`

use std::hint::black_box;

use zerog_controllers::*;
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{Model, Real};

/// One servo step, kept out of line so callgrind can count exactly it.
#[inline(never)]
fn measured_step<T: Real, R: Reference<T, 6>, L: ControlLaw<T, 6>>(
    controller: &mut Controller<T, 6, R, L>,
    period: T,
    q: &SVector<T, 6>,
    qd: &SVector<T, 6>,
) -> Command<T, 6> {
    controller.step(period, q, qd)
}

/// xorshift64*: reproducible, dependency-free.
struct Random(u64);

impl Random {
    fn uniform(&mut self, low: f64, high: f64) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        let bits = self.0.wrapping_mul(0x2545_f491_4f6c_dd1d) >> 11;
        low + (high - low) * bits as f64 / (1u64 << 53) as f64
    }
}

fn drive<T: Real, L: ControlLaw<T, 6>>(
    law: L,
    model: &Model<T, 6>,
    random: &mut Random,
    count: usize,
) {
    let (mut a, mut b) = ([[T::zero(); 5]; 6], [[T::zero(); 5]; 6]);
    for i in 0..6 {
        for l in 0..5 {
            a[i][l] = T::lit(random.uniform(-0.1, 0.1));
            b[i][l] = T::lit(random.uniform(-0.1, 0.1));
        }
    }
    let reference = FourierTrajectory::new(T::lit(0.5), SVector::zeros(), a, b).unwrap();
    let safety = SafetyConfig {
        torque_limit: SVector::repeat(T::lit(2e4)),
        torque_rate_limit: Some(SVector::repeat(T::lit(1e7))),
        fault_torque: FaultTorque::HoldLast,
    };
    let mut controller =
        Controller::new(model, GravityMode::Ground, reference, law, &safety).unwrap();
    let state = |random: &mut Random| {
        let q = SVector::<T, 6>::from_fn(|i, _| {
            let limits = model.joint(i).limits;
            T::lit(random.uniform(
                limits.lower.to_f64().max(-3.0),
                limits.upper.to_f64().min(3.0),
            ))
        });
        let qd = SVector::<T, 6>::from_fn(|_, _| T::lit(random.uniform(-2.0, 2.0)));
        (q, qd)
    };
    // Prime the filters and the rate limiter outside the measurement.
    let (q, qd) = state(random);
    black_box(controller.step(T::lit(1e-3), &q, &qd));
    for _ in 0..count {
        let (q, qd) = state(random);
        let time = T::lit(random.uniform(0.0, 100.0));
        let period = T::lit(random.uniform(0.9e-3, 1.1e-3));
        controller.set_time(time).unwrap();
        black_box(controller.step(period, &q, &qd)); // the first step after set_time
        let command = measured_step(&mut controller, black_box(period), &q, &qd);
        assert!(command.status.fault.is_none());
        black_box(command);
    }
}

fn run<T: Real>(which: &str, random: &mut Random, count: usize) {
    let model = Model::<f64, 6>::default_robot().cast::<T>();
    let inertia = SVector::<f64, 6>::from([2e3, 3e3, 650.0, 15.0, 13.0, 3.0]).map(T::lit);
    let (w, z) = (T::lit(30.0), T::one());
    let pd = PdGains::for_bandwidth(&inertia, w, z).unwrap();
    let bound = SVector::<T, 6>::from([700.0, 400.0, 300.0, 70.0, 60.0, 40.0].map(T::lit));
    let switching = |layer| {
        SwitchingGains::for_bound(&bound, T::lit(1.2), &inertia, T::lit(1e-3), T::lit(layer))
            .unwrap()
    };
    match which {
        "pd_plus" => drive(PdPlusLaw::new(pd).unwrap(), &model, random, count),
        "vs" => drive(
            VariableStructureLaw::new(pd, switching(0.0)).unwrap(),
            &model,
            random,
            count,
        ),
        "vs_layer" => drive(
            VariableStructureLaw::new(pd, switching(3.0)).unwrap(),
            &model,
            random,
            count,
        ),
        "cascade" => {
            let gains = CascadeGains::for_bandwidth(&inertia, w, z, T::lit(0.1), T::lit(2e-3));
            drive(
                CascadeLaw::new(&gains.unwrap()).unwrap(),
                &model,
                random,
                count,
            )
        }
        "computed_torque" => {
            let gains = ComputedTorqueGains::for_bandwidth(w, z).unwrap();
            drive(
                ComputedTorqueLaw::new(gains).unwrap(),
                &model,
                random,
                count,
            )
        }
        other => {
            eprintln!(
                "unknown controller {other:?}: pd_plus, vs, vs_layer, cascade, computed_torque"
            );
            std::process::exit(2);
        }
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() < 4 {
        eprintln!("usage: step_probe <controller> <seed> <count> [f32]");
        std::process::exit(2);
    }
    let seed: u64 = args[2].parse().expect("seed: an integer");
    let count: usize = args[3].parse().expect("count: an integer");
    let mut random = Random(seed.wrapping_mul(0x9e37_79b9_7f4a_7c15) | 1);
    if args.get(4).map(String::as_str) == Some("f32") {
        run::<f32>(&args[1], &mut random, count);
    } else {
        run::<f64>(&args[1], &mut random, count);
    }
}
