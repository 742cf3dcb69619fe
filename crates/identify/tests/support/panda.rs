//! A simulated Franka Panda (7 joints, the example-robot-data URDF in the dynamics crate's
//! fixtures) whose measured torque is what a real log gives: rigid body, armature and
//! friction of the truth, a constant offset per joint, an unmodelled Stribeck hump of the
//! friction at low speed, and sensor noise. Motion from a Fourier trajectory with exact
//! `q̇, q̈` (the estimate's difficulty is in the torque and the excitation, not in the
//! differentiation).

use std::path::PathBuf;

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::{ChainSelection, Model, RobotDescription, Workspace, inverse_dynamics};
use zerog_identify::{
    Derivative, DriveTerms, ExperimentRecord, FourierTrajectory, ParameterLayout, SplitMix64,
};

/// The URDF's rigid bodies, as a real arm's CAD model gives them (no drive parameters).
pub fn urdf_model() -> Model<f64, 7> {
    let path = PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("../dynamics/tests/fixtures/urdf/panda.urdf");
    let selection = ChainSelection {
        base: Some("panda_link0"),
        tip: Some("panda_hand"),
    };
    RobotDescription::from_urdf_file(path, &selection)
        .unwrap()
        .to_model()
        .unwrap()
}

/// The arm the torques come from: the URDF with armature, Coulomb and viscous friction (what
/// the 13 parameters per link model), and constant torque offsets.
pub fn truth() -> Model<f64, 7> {
    let mut model = urdf_model();
    let mut p = model.parameters();
    let drive: [[f64; 3]; 7] = [
        [0.30, 0.8, 0.9],
        [0.30, 0.9, 1.1],
        [0.25, 0.7, 0.6],
        [0.25, 0.8, 0.7],
        [0.10, 0.4, 0.25],
        [0.10, 0.3, 0.2],
        [0.05, 0.3, 0.15],
    ];
    for (j, d) in drive.iter().enumerate() {
        p.as_mut_slice()[13 * j + 10..13 * j + 13].copy_from_slice(d);
    }
    model.set_parameters(&p).unwrap();
    model
        .set_torque_offsets(&[0.6, -1.2, 0.4, 0.9, -0.3, 0.2, -0.15])
        .unwrap();
    model
}

/// The full parameter vector of [`truth`] in [`layout`]'s columns.
pub fn truth_vector() -> Vec<f64> {
    let truth = truth();
    let mut x = truth.parameters().as_slice().to_vec();
    x.extend_from_slice(truth.torque_offsets());
    x
}

pub fn layout() -> ParameterLayout {
    ParameterLayout::new(
        7,
        DriveTerms {
            torque_offsets: true,
            ..DriveTerms::none()
        },
    )
    .unwrap()
}

/// How an experiment is made.
pub struct Experiment {
    /// Peak excursion of each joint about its offset [rad]: small ones leave directions
    /// poorly excited.
    pub amplitude: [f64; 7],
    /// Peak static-minus-Coulomb friction of the Stribeck hump [N m], per joint, and its
    /// velocity scale [rad/s].
    pub stribeck: ([f64; 7], f64),
    /// Noise standard deviation [N m] per joint.
    pub noise: [f64; 7],
    pub samples: usize,
    pub seed: u64,
}

/// Mid-range joint positions (joint 4's and 6's ranges do not contain 0).
const CENTRE: [f64; 7] = [0.0, 0.0, 0.0, -1.6, 0.0, 1.8, 0.0];

/// The record: 5 harmonics of a 0.1 Hz fundamental at 100 Hz, random coefficients scaled to
/// the amplitudes.
pub fn record(e: &Experiment) -> ExperimentRecord {
    let mut rng = SplitMix64::new(e.seed);
    let harmonics = 5;
    let fundamental = 2.0 * std::f64::consts::PI * 0.1;
    let period = 0.01;
    let mut trajectory = FourierTrajectory {
        fundamental,
        a: (0..7)
            .map(|_| (0..harmonics).map(|_| rng.normal()).collect())
            .collect(),
        b: (0..7)
            .map(|_| (0..harmonics).map(|_| rng.normal()).collect())
            .collect(),
        offset: CENTRE.to_vec(),
    };
    let times: Vec<f64> = (0..e.samples).map(|k| k as f64 * period).collect();
    // Scale each joint's coefficients to its peak excursion (q − q0 is linear in them).
    for j in 0..7 {
        let peak = times
            .iter()
            .map(|&t| (trajectory.evaluate(t, Derivative::Position)[j] - CENTRE[j]).abs())
            .fold(0.0, f64::max);
        let k = e.amplitude[j] / peak;
        trajectory.a[j].iter_mut().for_each(|v| *v *= k);
        trajectory.b[j].iter_mut().for_each(|v| *v *= k);
    }
    let truth = truth();
    let mut ws = Workspace::new();
    let mut signals: [Vec<Vec<f64>>; 4] = std::array::from_fn(|_| vec![Vec::new(); 7]);
    let (hump, speed) = e.stribeck;
    for &t in &times {
        let v = |d| SVector::<f64, 7>::from_vec(trajectory.evaluate(t, d));
        let (q, qd, qdd) = (
            v(Derivative::Position),
            v(Derivative::Velocity),
            v(Derivative::Acceleration),
        );
        let tau = inverse_dynamics(&truth, &mut ws, &q, &qd, &qdd);
        for j in 0..7 {
            let stribeck = hump[j] * (-(qd[j] / speed).powi(2)).exp() * qd[j].signum();
            signals[0][j].push(q[j]);
            signals[1][j].push(qd[j]);
            signals[2][j].push(qdd[j]);
            signals[3][j].push(tau[j] + stribeck + e.noise[j] * rng.normal());
        }
    }
    let [q, qd, qdd, tau] = signals;
    ExperimentRecord::new(times, q)
        .unwrap()
        .with_velocities(qd)
        .unwrap()
        .with_accelerations(qdd)
        .unwrap()
        .with_torques(tau)
        .unwrap()
}
