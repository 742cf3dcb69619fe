//! The step's cost must not depend on its inputs: callgrind counts the instructions of each
//! call of `step_probe`'s `measured_step` (one servo step) over random states, velocities,
//! periods and trajectory times (4 seeds × 25 steps per controller, each seed a different
//! random Fourier trajectory), and the spread max/min must stay under 1 %. Instruction counts
//! are exact and repeatable where times on a shared VM are not.
//!
//! What varies at all: libm's `sin`/`cos` take slightly different paths for different
//! arguments (a few tens of instructions out of ~4000), and the sign tests of friction and
//! VS. Skipped, with a message, only when valgrind is not installed.
#![cfg(feature = "std")]

use std::path::Path;
use std::process::Command;

const CONTROLLERS: [&str; 5] = ["pd_plus", "vs", "vs_layer", "cascade", "computed_torque"];
const SEEDS: u64 = 4;
const STEPS_PER_SEED: usize = 25;
const SYMBOL: &str = "step_probe::measured_step";

fn valgrind_available() -> bool {
    Command::new("valgrind")
        .arg("--version")
        .output()
        .is_ok_and(|o| o.status.success())
}

/// Instruction counts of every measured step of one probe run.
fn counts(controller: &str, seed: u64, precision: &str, dir: &Path) -> Vec<u64> {
    let out = dir.join(format!("{controller}-{precision}-{seed}.out"));
    let status = Command::new("valgrind")
        .arg("--tool=callgrind")
        .arg(format!("--toggle-collect={SYMBOL}"))
        .arg(format!("--dump-after={SYMBOL}"))
        .arg(format!("--callgrind-out-file={}", out.display()))
        .arg(env!("CARGO_BIN_EXE_step_probe"))
        .args([
            controller,
            &seed.to_string(),
            &STEPS_PER_SEED.to_string(),
            precision,
        ])
        .output()
        .expect("valgrind runs");
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    // One dump per call: <out>.1, <out>.2, …, each with a `totals:` line.
    (1..=STEPS_PER_SEED)
        .map(|k| {
            let path = format!("{}.{k}", out.display());
            let text = std::fs::read_to_string(&path).unwrap_or_else(|e| panic!("{path}: {e}"));
            let totals = text
                .lines()
                .find_map(|l| l.strip_prefix("totals:"))
                .expect("totals line");
            totals.trim().parse().expect("an instruction count")
        })
        .collect()
}

#[test]
fn step_cost_does_not_depend_on_inputs() {
    if !valgrind_available() {
        eprintln!("SKIPPED: valgrind is not installed; the instruction-count check did not run");
        return;
    }
    let dir = std::env::temp_dir().join(format!("zerog-callgrind-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut failures = Vec::new();
    for precision in ["f64", "f32"] {
        for controller in CONTROLLERS {
            let all: Vec<u64> = (1..=SEEDS)
                .flat_map(|s| counts(controller, s, precision, &dir))
                .collect();
            assert_eq!(all.len(), SEEDS as usize * STEPS_PER_SEED);
            let (min, max) = (*all.iter().min().unwrap(), *all.iter().max().unwrap());
            assert!(
                min > 500,
                "{controller}: {min} instructions: the probe measured nothing"
            );
            let spread = max as f64 / min as f64 - 1.0;
            println!(
                "{controller:16} {precision}: {min}..{max} instructions per step, spread {:.3} %",
                spread * 100.0
            );
            if spread >= 0.01 {
                failures.push(format!(
                    "{controller} {precision}: spread {:.2} %",
                    spread * 100.0
                ));
            }
        }
    }
    std::fs::remove_dir_all(&dir).ok();
    assert!(failures.is_empty(), "{failures:?}");
}
