//! Runs one dynamics algorithm `CALLS` times inside `measured_calls`, so that
//! `valgrind --tool=callgrind --toggle-collect=*measured_calls*` counts its instructions per
//! call exactly (`benches/instructions.sh` does that for every algorithm and robot).
//!
//! Usage: `instruction_probe ALGORITHM ROBOT SCALAR CALLS [time]` with ALGORITHM one of rnea,
//! gravity, mass_matrix, coriolis, forward_dynamics, regressor; ROBOT kr210, ur5 or ur10; SCALAR
//! f64 or f32. With `time`, it times the same calls instead: rounds of about 200 000 calls (the
//! `CALLS` states over and over), and prints the best round's nanoseconds per call.
//! `benches/ab.sh` runs two revisions' probes this way, interleaved, to rank a change; the best
//! round is what a loaded shared machine lets through least distorted.

use std::hint::black_box;

use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{
    Model, Real, Regressor, Workspace, coriolis_matrix, forward_dynamics, gravity_torque,
    mass_matrix, regressor, rnea,
};

#[path = "../benches/robots.rs"]
mod robots;
use robots::robot;

#[inline(never)]
fn measured_calls<T: Real>(algorithm: &str, model: &Model<T, 6>, states: &[[SVector<T, 6>; 4]]) {
    let mut ws = Workspace::new();
    let mut y = Regressor::default();
    for [q, qd, qdd, tau] in states {
        match algorithm {
            "rnea" => {
                black_box(rnea(model, &mut ws, q, qd, qdd));
            }
            "gravity" => {
                black_box(gravity_torque(model, &mut ws, q));
            }
            "mass_matrix" => {
                black_box(mass_matrix(model, q));
            }
            "coriolis" => {
                black_box(coriolis_matrix(model, &mut ws, q, qd));
            }
            "forward_dynamics" => {
                black_box(forward_dynamics(model, &mut ws, q, qd, tau).ok());
            }
            "regressor" => {
                regressor(model, &mut ws, q, qd, qdd, &mut y);
                black_box(&y);
            }
            other => panic!("unknown algorithm {other}"),
        }
    }
}

/// Calls per timed round: long enough that the clock's resolution vanishes (a mass matrix is
/// ~100 ns), short enough that few rounds are hit by the machine's other work. Each pass over
/// the states also enters `measured_calls`, which makes a fresh workspace (zeroing a few
/// hundred bytes, once per `CALLS` calls): a small cost that both sides of an A/B pay.
const CALLS_PER_ROUND: usize = 200_000;
const ROUNDS: usize = 15;

/// The best of `ROUNDS` rounds, in nanoseconds per call.
fn best_time_per_call<T: Real>(
    algorithm: &str,
    model: &Model<T, 6>,
    states: &[[SVector<T, 6>; 4]],
) -> f64 {
    let passes = CALLS_PER_ROUND.div_ceil(states.len());
    (0..ROUNDS)
        .map(|_| {
            let start = std::time::Instant::now();
            for _ in 0..passes {
                measured_calls(algorithm, model, states);
            }
            start.elapsed().as_secs_f64() * 1e9 / (passes * states.len()) as f64
        })
        .fold(f64::INFINITY, f64::min)
}

fn run<T: Real>(algorithm: &str, model: Model<f64, 6>, calls: usize, time: bool) {
    let model: Model<T, 6> = model.cast();
    let mut seed = 0x9E37_79B9_7F4A_7C15u64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        T::lit(lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64))
    };
    let states: Vec<[SVector<T, 6>; 4]> = (0..calls)
        .map(|_| {
            [
                SVector::from_fn(|_, _| uniform(-3.0, 3.0)),
                SVector::from_fn(|_, _| uniform(-2.0, 2.0)),
                SVector::from_fn(|_, _| uniform(-5.0, 5.0)),
                SVector::from_fn(|_, _| uniform(-100.0, 100.0)),
            ]
        })
        .collect();
    if time {
        println!("{:.1}", best_time_per_call(algorithm, &model, &states));
    } else {
        measured_calls(algorithm, &model, &states);
    }
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if !(5..=6).contains(&args.len()) {
        eprintln!("usage: instruction_probe ALGORITHM ROBOT f64|f32 CALLS [time]");
        std::process::exit(2);
    }
    let time = match args.get(5).map(String::as_str) {
        None => false,
        Some("time") => true,
        Some(other) => panic!("the fifth argument can only be `time`, not {other}"),
    };
    let calls: usize = args[4].parse().expect("CALLS must be a whole number");
    assert!(calls > 0, "CALLS must be at least 1");
    let model = robot(&args[2]);
    match args[3].as_str() {
        "f64" => run::<f64>(&args[1], model, calls, time),
        "f32" => run::<f32>(&args[1], model, calls, time),
        other => panic!("scalar must be f64 or f32, not {other}"),
    }
}
