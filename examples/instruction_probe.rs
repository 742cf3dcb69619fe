//! Runs one dynamics algorithm `CALLS` times inside `measured_calls`, so that
//! `valgrind --tool=callgrind --toggle-collect=*measured_calls*` counts its instructions per
//! call exactly (`benches/instructions.sh` does that for every algorithm and robot).
//!
//! Usage: `instruction_probe ALGORITHM ROBOT SCALAR CALLS` with ALGORITHM one of rnea, gravity,
//! mass_matrix, coriolis, forward_dynamics, regressor; ROBOT kr210, ur5 or ur10; SCALAR f64 or
//! f32.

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
                black_box(mass_matrix(model, &mut ws, q));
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

fn run<T: Real>(algorithm: &str, model: Model<f64, 6>, calls: usize) {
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
    measured_calls(algorithm, &model, &states);
}

fn main() {
    let args: Vec<String> = std::env::args().collect();
    if args.len() != 5 {
        eprintln!("usage: instruction_probe ALGORITHM ROBOT f64|f32 CALLS");
        std::process::exit(2);
    }
    let calls: usize = args[4].parse().expect("CALLS must be a whole number");
    let model = robot(&args[2]);
    match args[3].as_str() {
        "f64" => run::<f64>(&args[1], model, calls),
        "f32" => run::<f32>(&args[1], model, calls),
        other => panic!("scalar must be f64 or f32, not {other}"),
    }
}
