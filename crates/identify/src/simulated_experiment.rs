//! A simulated identification experiment on the dynamics crate's plant: the arm tracks an
//! excitation trajectory under inverse-dynamics feedforward plus PD feedback, integrated by
//! RK4, and the record keeps the state, the plant's acceleration at that state and the applied
//! torque (optionally with Gaussian torque noise). Since `τ = M q̈ + C q̇ + g + friction` holds at
//! every recorded sample to rounding, the data identify the model's parameters exactly.

use zerog_dynamics::nalgebra::SVector;
use zerog_dynamics::simulate::{Integrator, State, plant_acceleration, step};
use zerog_dynamics::{Model, Workspace, inverse_dynamics};

use crate::error::{IdentifyError, require};
use crate::fourier_trajectory::{Derivative, FourierTrajectory};
use crate::random::SplitMix64;
use crate::record::ExperimentRecord;

/// How to run the simulated experiment.
#[derive(Clone, Debug, PartialEq)]
pub struct SimulationOptions {
    /// Integration step (s).
    pub step: f64,
    /// Number of recorded samples.
    pub samples: usize,
    /// Integration steps per recorded sample.
    pub steps_per_sample: usize,
    /// Proportional gain of the computed-torque loop [1/s²] (it acts on accelerations).
    pub stiffness: f64,
    /// Derivative gain [1/s].
    pub damping: f64,
    /// Standard deviation of white Gaussian noise added to each recorded torque [N m] (0 for
    /// none), per joint.
    pub torque_noise: Vec<f64>,
    /// Seed of the noise.
    pub seed: u64,
}

impl Default for SimulationOptions {
    fn default() -> Self {
        Self {
            step: 1e-3,
            samples: 1000,
            steps_per_sample: 10,
            stiffness: 400.0,
            damping: 40.0,
            torque_noise: Vec::new(),
            seed: 1,
        }
    }
}

/// Runs the experiment: records `samples` states every `steps_per_sample` steps, with `q̇`
/// and `q̈` exact and `τ` the torque applied (plus noise).
pub fn simulate_experiment<const N: usize>(
    model: &Model<f64, N>,
    trajectory: &FourierTrajectory,
    options: &SimulationOptions,
) -> Result<ExperimentRecord, IdentifyError> {
    require(
        options.step > 0.0 && options.step.is_finite(),
        "simulation step [s]",
        options.step,
        "a positive number",
    )?;
    require(
        options.steps_per_sample >= 1,
        "steps per sample",
        options.steps_per_sample,
        "at least 1",
    )?;
    if trajectory.dof() != N {
        return Err(IdentifyError::LengthMismatch {
            what: "trajectory (number of joints)".into(),
            expected: N,
            found: trajectory.dof(),
        });
    }
    let noise = if options.torque_noise.is_empty() {
        vec![0.0; N]
    } else {
        options.torque_noise.clone()
    };
    if noise.len() != N {
        return Err(IdentifyError::LengthMismatch {
            what: "torque noise (per joint)".into(),
            expected: N,
            found: noise.len(),
        });
    }
    let vector = |v: Vec<f64>| SVector::<f64, N>::from_fn(|i, _| v[i]);
    let mut ws = Workspace::new();
    let mut rng = SplitMix64::new(options.seed);
    let mut state = State {
        q: vector(trajectory.evaluate(0.0, Derivative::Position)),
        qd: vector(trajectory.evaluate(0.0, Derivative::Velocity)),
    };
    let mut time = Vec::with_capacity(options.samples);
    let mut signals: [Vec<Vec<f64>>; 4] =
        std::array::from_fn(|_| vec![Vec::with_capacity(options.samples); N]);
    let mut t = 0.0;
    for k in 0..options.samples * options.steps_per_sample {
        let q_ref = vector(trajectory.evaluate(t, Derivative::Position));
        let qd_ref = vector(trajectory.evaluate(t, Derivative::Velocity));
        let qdd_ref = vector(trajectory.evaluate(t, Derivative::Acceleration));
        let command =
            qdd_ref + (q_ref - state.q) * options.stiffness + (qd_ref - state.qd) * options.damping;
        let tau = inverse_dynamics(model, &mut ws, &state.q, &state.qd, &command);
        if k % options.steps_per_sample == 0 {
            let qdd =
                plant_acceleration(model, &mut ws, &state.q, &state.qd, &tau).map_err(|e| {
                    IdentifyError::SolverFailed {
                        problem: "simulated experiment".into(),
                        status: format!("{e:?}"),
                    }
                })?;
            time.push(t);
            for j in 0..N {
                signals[0][j].push(state.q[j]);
                signals[1][j].push(state.qd[j]);
                signals[2][j].push(qdd[j]);
                signals[3][j].push(tau[j] + noise[j] * rng.normal());
            }
        }
        step(
            model,
            &mut ws,
            &mut state,
            &tau,
            options.step,
            Integrator::RungeKutta4,
        )
        .map_err(|e| IdentifyError::SolverFailed {
            problem: "simulated experiment".into(),
            status: format!("{e:?}"),
        })?;
        t += options.step;
    }
    let [q, qd, qdd, tau] = signals;
    ExperimentRecord::new(time, q)?
        .with_velocities(qd)?
        .with_accelerations(qdd)?
        .with_torques(tau)
}
