//! Shared pieces of the dynamics tests: a small deterministic random source and the robots.
#![allow(dead_code)]

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{ChainSelection, Model, RobotDescription};

pub const FIXTURES: &str = concat!(env!("CARGO_MANIFEST_DIR"), "/tests/fixtures");

/// SplitMix64: deterministic, dependency-free, good enough to draw test states.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Self {
        Self(seed)
    }

    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }

    /// Uniform in [lo, hi).
    pub fn uniform(&mut self, lo: f64, hi: f64) -> f64 {
        let unit = (self.next_u64() >> 11) as f64 / (1u64 << 53) as f64;
        lo + (hi - lo) * unit
    }

    pub fn vector<const N: usize>(&mut self, lo: f64, hi: f64) -> SVector<f64, N> {
        SVector::from_fn(|_, _| self.uniform(lo, hi))
    }
}

/// A fixture robot's chain, as the Pinocchio fixtures choose it.
pub fn fixture_robot<const N: usize>(
    name: &str,
    base: Option<&str>,
    tip: Option<&str>,
) -> Model<f64, N> {
    let path = format!("{FIXTURES}/urdf/{name}.urdf");
    RobotDescription::from_urdf_file(path, &ChainSelection { base, tip })
        .unwrap()
        .to_model()
        .unwrap()
}

/// The same model with random armature and friction, so the drive terms are exercised.
pub fn with_random_drive<const N: usize>(model: &Model<f64, N>, rng: &mut Rng) -> Model<f64, N> {
    let mut p = model.parameters();
    for link in p.links.iter_mut() {
        link[10] = rng.uniform(0.0, 2.0);
        link[11] = rng.uniform(0.0, 5.0);
        link[12] = rng.uniform(0.0, 3.0);
    }
    let mut m = model.clone();
    m.set_parameters(&p).unwrap();
    m
}

pub fn norm(x: &[f64]) -> f64 {
    x.iter().map(|v| v * v).sum::<f64>().sqrt()
}

pub fn relative_error(got: &[f64], want: &[f64]) -> f64 {
    let d: Vec<f64> = got.iter().zip(want).map(|(a, b)| a - b).collect();
    norm(&d) / norm(want).max(1e-300)
}
