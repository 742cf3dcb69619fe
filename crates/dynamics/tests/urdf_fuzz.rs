//! No input panics the loader: mutated real URDFs (numbers replaced by NaN, infinities,
//! negatives and junk; byte ranges deleted, duplicated or truncated; joint types and link
//! references swapped) must give `Ok` or a typed `Err`, and a model that loads must evaluate.
//!
//! `cargo test` runs 1500 cases; a long campaign is `ZEROG_FUZZ_CASES=200000 cargo test
//! --release -p zerog-dynamics --test urdf_fuzz` (BENCHMARKS.md records the last one). The
//! command `cargo run --release -p zerog-dynamics --example fuzz_urdf -- --cases N` adds deep
//! nesting, long chains, duplicated elements and extreme numbers, on a 2 MiB stack.

mod common;

use common::FIXTURES;
use proptest::prelude::*;
use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{ChainSelection, RobotDescription, Workspace, gravity_torque, rnea};

fn seeds() -> Vec<String> {
    [
        "urdf/ur5.urdf",
        "urdf/synthetic7.urdf",
        "urdf/panda.urdf",
        "../../data/kr210l150.urdf",
    ]
    .iter()
    .map(|p| std::fs::read_to_string(format!("{FIXTURES}/{p}")).unwrap())
    .collect()
}

fn cases() -> u32 {
    std::env::var("ZEROG_FUZZ_CASES")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(1500)
}

const JUNK: &[&str] = &[
    "nan",
    "NaN",
    "inf",
    "-inf",
    "-1",
    "-1e308",
    "1e308",
    "",
    "abc",
    "0",
    "1 2",
    "-0",
    "1e-320",
    "0 0 0",
    "1 1",
    "floating",
    "planar",
    "spherical",
    "fixed",
    "continuous",
    "prismatic",
    "base_link",
    "link_3",
    "world",
    "<",
    ">",
    "\"",
    "&amp;",
    "<link name=\"x\"/>",
];

#[derive(Debug, Clone)]
enum Mutation {
    /// Replace the value of the k-th attribute (counted over the file) with junk.
    Attribute(usize, usize),
    /// Delete bytes [start, start + len).
    Delete(usize, usize),
    /// Duplicate bytes [start, start + len) in place.
    Duplicate(usize, usize),
    /// Keep only the first fraction of the file.
    Truncate(usize),
}

fn mutation() -> impl Strategy<Value = Mutation> {
    prop_oneof![
        4 => (any::<usize>(), 0..JUNK.len()).prop_map(|(k, j)| Mutation::Attribute(k, j)),
        1 => (any::<usize>(), 1usize..200).prop_map(|(s, l)| Mutation::Delete(s, l)),
        1 => (any::<usize>(), 1usize..400).prop_map(|(s, l)| Mutation::Duplicate(s, l)),
        1 => any::<usize>().prop_map(Mutation::Truncate),
    ]
}

fn apply(text: &str, m: &Mutation) -> String {
    let bytes = text.as_bytes();
    let n = bytes.len();
    if n == 0 {
        return String::new();
    }
    let out: Vec<u8> = match *m {
        Mutation::Attribute(k, j) => {
            let quotes: Vec<usize> = text.match_indices("=\"").map(|(i, _)| i + 2).collect();
            if quotes.is_empty() {
                return text.to_string();
            }
            let start = quotes[k % quotes.len()];
            let end = start + text[start..].find('"').unwrap_or(0);
            [&bytes[..start], JUNK[j].as_bytes(), &bytes[end..]].concat()
        }
        Mutation::Delete(s, l) => {
            let s = s % n;
            [&bytes[..s], &bytes[(s + l).min(n)..]].concat()
        }
        Mutation::Duplicate(s, l) => {
            let s = s % n;
            let e = (s + l).min(n);
            [&bytes[..e], &bytes[s..e], &bytes[e..]].concat()
        }
        Mutation::Truncate(s) => bytes[..s % n].to_vec(),
    };
    String::from_utf8_lossy(&out).into_owned()
}

/// Whatever loads must also build and evaluate (non-finite torques are allowed, panics are not).
fn evaluate(d: &RobotDescription) {
    fn run<const N: usize>(d: &RobotDescription) {
        if let Ok(model) = d.to_model::<f64, N>() {
            let mut ws = Workspace::new();
            let q = SVector::<f64, N>::from_element(0.3);
            std::hint::black_box(rnea(&model, &mut ws, &q, &q, &q));
            std::hint::black_box(gravity_torque(&model, &mut ws, &q));
        }
    }
    match d.dof() {
        5 => run::<5>(d),
        6 => run::<6>(d),
        7 => run::<7>(d),
        _ => {}
    }
}

proptest! {
    #![proptest_config(ProptestConfig { cases: cases(), ..ProptestConfig::default() })]

    #[test]
    fn mutated_urdfs_never_panic(seed in 0usize..4, mutations in prop::collection::vec(mutation(), 1..4)) {
        let mut text = seeds()[seed].clone();
        for m in &mutations {
            text = apply(&text, m);
        }
        for selection in [ChainSelection::default(), ChainSelection { base: None, tip: Some("tool0") }] {
            if let Ok(d) = RobotDescription::from_urdf_str(&text, &selection) {
                evaluate(&d);
            }
        }
    }
}
