//! zerog side by side with Pinocchio 4.1 (C++, header-only, -O3 -DNDEBUG) and dynibo 0.5.3
//! (Rust), in one run, on the same URDFs and the same 100 random states, each timed the same
//! way: the median over 7 repeats of ns per call over passes through all states, best of 3
//! interleaved rounds (the machine is shared, so rounds alternate between the libraries).
//!
//! Run: `benches/peers/run.sh` (builds the Pinocchio program from the `pin` wheel, then runs
//! `cargo bench --bench peers`). Without the Pinocchio program, its column says how to build it.

#[path = "peers/dynibo_peer.rs"]
mod dynibo_peer;

use std::collections::BTreeMap;
use std::hint::black_box;
use std::io::Write;
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

use dynibo_peer::PeerState;
use zerog::dynamics::nalgebra::SVector;
use zerog::dynamics::{
    ChainSelection, Model, Regressor, RobotDescription, Workspace, coriolis_matrix,
    forward_dynamics, gravity_torque, mass_matrix, regressor, rnea,
};

const ALGORITHMS: [&str; 6] = [
    "rnea",
    "gravity",
    "mass_matrix",
    "coriolis",
    "forward_dynamics",
    "regressor",
];
const STATES: usize = 100;
const ROUNDS: usize = 3;
const REPEATS: usize = 7;

fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// Median ns per call of `f(i)` over REPEATS repeats of enough passes to last ~40 ms.
fn time(f: &mut dyn FnMut(usize)) -> f64 {
    let mut passes = 1usize;
    loop {
        let t = Instant::now();
        for _ in 0..passes {
            for i in 0..STATES {
                f(i);
            }
        }
        if t.elapsed().as_secs_f64() > 0.04 || passes > 1 << 20 {
            break;
        }
        passes *= 2;
    }
    let mut samples: Vec<f64> = (0..REPEATS)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..passes {
                for i in 0..STATES {
                    f(i);
                }
            }
            t.elapsed().as_secs_f64() * 1e9 / (passes * STATES) as f64
        })
        .collect();
    samples.sort_by(f64::total_cmp);
    samples[REPEATS / 2]
}

fn states() -> Vec<PeerState> {
    let mut seed = 0x5DEE_CE66_D1CEu64;
    let mut uniform = |lo: f64, hi: f64| {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        lo + (hi - lo) * ((seed >> 11) as f64 / (1u64 << 53) as f64)
    };
    (0..STATES)
        .map(|_| PeerState {
            q: (0..6).map(|_| uniform(-1.5, 1.5)).collect(),
            qd: (0..6).map(|_| uniform(-2.0, 2.0)).collect(),
            qdd: (0..6).map(|_| uniform(-5.0, 5.0)).collect(),
            tau: (0..6).map(|_| uniform(-100.0, 100.0)).collect(),
        })
        .collect()
}

fn zerog_times(model: &Model<f64, 6>, states: &[PeerState]) -> BTreeMap<&'static str, f64> {
    let v = |x: &[f64]| SVector::<f64, 6>::from_column_slice(x);
    let s: Vec<[SVector<f64, 6>; 4]> = states
        .iter()
        .map(|p| [v(&p.q), v(&p.qd), v(&p.qdd), v(&p.tau)])
        .collect();
    let mut ws = Workspace::new();
    let mut y = Regressor::default();
    let mut out = BTreeMap::new();
    out.insert(
        "rnea",
        time(&mut |i| {
            black_box(rnea(model, &mut ws, &s[i][0], &s[i][1], &s[i][2]));
        }),
    );
    out.insert(
        "gravity",
        time(&mut |i| {
            black_box(gravity_torque(model, &mut ws, &s[i][0]));
        }),
    );
    out.insert(
        "mass_matrix",
        time(&mut |i| {
            black_box(mass_matrix(model, &s[i][0]));
        }),
    );
    out.insert(
        "coriolis",
        time(&mut |i| {
            black_box(coriolis_matrix(model, &mut ws, &s[i][0], &s[i][1]));
        }),
    );
    out.insert(
        "forward_dynamics",
        time(&mut |i| {
            black_box(forward_dynamics(model, &mut ws, &s[i][0], &s[i][1], &s[i][3]).ok());
        }),
    );
    out.insert(
        "regressor",
        time(&mut |i| {
            regressor(model, &mut ws, &s[i][0], &s[i][1], &s[i][2], &mut y);
            black_box(&y);
        }),
    );
    out
}

fn pinocchio_times(
    binary: &Path,
    urdf: &Path,
    tip: &str,
    states_file: &Path,
) -> Result<BTreeMap<String, f64>, String> {
    let output = Command::new(binary)
        .arg(urdf)
        .arg(tip)
        .arg(states_file)
        .args(["--seconds", "0.3"])
        .output()
        .map_err(|e| format!("cannot run {}: {e}", binary.display()))?;
    if !output.status.success() {
        return Err(String::from_utf8_lossy(&output.stderr).into_owned());
    }
    let mut out = BTreeMap::new();
    for line in String::from_utf8_lossy(&output.stdout).lines() {
        let f: Vec<&str> = line.split_whitespace().collect();
        if f.len() >= 3 && f[0] == "pinocchio" && f[1] != "version" {
            out.insert(
                f[1].to_string(),
                f[2].parse::<f64>().map_err(|e| e.to_string())?,
            );
        }
    }
    Ok(out)
}

fn keep_best(best: &mut BTreeMap<String, f64>, key: &str, value: f64) {
    let e = best.entry(key.to_string()).or_insert(f64::INFINITY);
    *e = e.min(value);
}

fn main() {
    // `cargo bench` passes --bench; there are no options.
    let states = states();
    let states_file =
        std::env::temp_dir().join(format!("zerog_peer_states_{}.txt", std::process::id()));
    {
        let mut f = std::fs::File::create(&states_file).unwrap();
        writeln!(f, "6 {STATES}").unwrap();
        for s in &states {
            let all: Vec<String> = [&s.q, &s.qd, &s.qdd, &s.tau]
                .iter()
                .flat_map(|v| v.iter())
                .map(|x| format!("{x:.17e}"))
                .collect();
            writeln!(f, "{}", all.join(" ")).unwrap();
        }
    }
    let pinocchio = root().join("benches/peers/build/pinocchio_bench");
    let fixtures = root().join("crates/dynamics/tests/fixtures/urdf");
    let robots = [
        ("kr210", root().join("crates/dynamics/data/kr210l150.urdf")),
        ("ur5", fixtures.join("ur5.urdf")),
        ("ur10", fixtures.join("ur10.urdf")),
    ];
    println!(
        "zerog vs Pinocchio 4.1 (C++) vs dynibo 0.5.3: ns per call, median of {REPEATS} repeats, best of {ROUNDS} interleaved rounds, {STATES} random states"
    );
    for (name, urdf) in robots {
        let model: Model<f64, 6> = RobotDescription::from_urdf_file(
            &urdf,
            &ChainSelection {
                base: None,
                tip: Some("tool0"),
            },
        )
        .unwrap()
        .to_model()
        .unwrap();
        let (mut z, mut p, mut d) = (BTreeMap::new(), BTreeMap::new(), BTreeMap::new());
        let mut pinocchio_error = None;
        let mut dynibo_error = None;
        let mut dynibo_check = None;
        for _ in 0..ROUNDS {
            for (k, v) in zerog_times(&model, &states) {
                keep_best(&mut z, k, v);
            }
            if pinocchio.exists() {
                match pinocchio_times(&pinocchio, &urdf, "tool0", &states_file) {
                    Ok(times) => times.iter().for_each(|(k, v)| keep_best(&mut p, k, *v)),
                    Err(e) => pinocchio_error = Some(e),
                }
            } else {
                pinocchio_error = Some("not built: run benches/peers/run.sh".into());
            }
            match dynibo_peer::run(&urdf, "tool0", &states, &mut |f| time(f)) {
                Ok((times, check)) => {
                    times.iter().for_each(|(k, v)| keep_best(&mut d, k, *v));
                    dynibo_check = Some(check);
                }
                Err(e) => dynibo_error = Some(e),
            }
        }
        // The peers must compute the same thing: dynibo at state 0 against zerog.
        if let Some(check) = &dynibo_check {
            let v = |x: &[f64]| SVector::<f64, 6>::from_column_slice(x);
            let mut ws = Workspace::new();
            let s = &states[0];
            let tau = rnea(&model, &mut ws, &v(&s.q), &v(&s.qd), &v(&s.qdd));
            let rel = (v(&check.rnea) - tau).norm() / tau.norm();
            assert!(
                rel < 1e-9,
                "{name}: dynibo's RNEA differs from zerog's by {rel:e}"
            );
        }
        println!("\n{name}");
        println!(
            "  {:<17} {:>9} {:>11} {:>8} {:>9} {:>8}",
            "algorithm", "zerog", "pinocchio", "ratio", "dynibo", "ratio"
        );
        for algo in ALGORITHMS {
            let zt = z[algo];
            let cell = |peer: &BTreeMap<String, f64>| match peer.get(algo) {
                Some(t) => (format!("{t:.0}"), format!("{:.2}x", t / zt)),
                None => ("-".into(), "-".into()),
            };
            let (pt, pr) = cell(&p);
            let (dt, dr) = cell(&d);
            println!("  {algo:<17} {zt:>9.0} {pt:>11} {pr:>8} {dt:>9} {dr:>8}");
        }
        if let Some(e) = pinocchio_error {
            println!("  pinocchio: {}", e.trim());
        }
        if let Some(e) = dynibo_error {
            println!("  dynibo: {e}");
        }
    }
    let _ = std::fs::remove_file(&states_file);
    println!("\nratio = peer time / zerog time (above 1: zerog is faster)");
}
