//! A plant for closed-loop tests and examples: integrates the forward dynamics of a model under
//! applied joint torques, the model's own friction opposing the motion.

use nalgebra::SVector;

use crate::forward_dynamics::{DynamicsError, forward_dynamics};
use crate::inverse_dynamics::friction_torque;
use crate::model::Model;
use crate::{Real, Workspace};

/// The state of the arm.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct State<T: Real, const N: usize> {
    /// Joint positions.
    pub q: SVector<T, N>,
    /// Joint velocities.
    pub qd: SVector<T, N>,
}

/// How to advance the state by one step.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Integrator {
    /// `q̇ += h q̈(q, q̇)`, then `q += h q̇` with the new velocity: one dynamics evaluation,
    /// first order, but symplectic for conservative systems (bounded energy error).
    SemiImplicitEuler,
    /// Classical fourth-order Runge–Kutta: four dynamics evaluations, error O(h⁴).
    RungeKutta4,
}

/// Accelerations under applied torque `tau`, friction `fc sign(q̇) + fv q̇` subtracted.
pub fn plant_acceleration<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Result<SVector<T, N>, DynamicsError> {
    let net = tau - friction_torque(model, qd);
    forward_dynamics(model, ws, q, qd, &net)
}

/// Advances `state` by `dt` with `tau` held constant over the step.
pub fn step<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    state: &mut State<T, N>,
    tau: &SVector<T, N>,
    dt: T,
    integrator: Integrator,
) -> Result<(), DynamicsError> {
    match integrator {
        Integrator::SemiImplicitEuler => {
            let qdd = plant_acceleration(model, ws, &state.q, &state.qd, tau)?;
            state.qd += qdd * dt;
            state.q += state.qd * dt;
        }
        Integrator::RungeKutta4 => {
            let half = dt * T::lit(0.5);
            let (q0, v0) = (state.q, state.qd);
            let a1 = plant_acceleration(model, ws, &q0, &v0, tau)?;
            let (q2, v2) = (q0 + v0 * half, v0 + a1 * half);
            let a2 = plant_acceleration(model, ws, &q2, &v2, tau)?;
            let (q3, v3) = (q0 + v2 * half, v0 + a2 * half);
            let a3 = plant_acceleration(model, ws, &q3, &v3, tau)?;
            let (q4, v4) = (q0 + v3 * dt, v0 + a3 * dt);
            let a4 = plant_acceleration(model, ws, &q4, &v4, tau)?;
            let sixth = dt / T::lit(6.0);
            let two = T::lit(2.0);
            state.q = q0 + (v0 + v2 * two + v3 * two + v4) * sixth;
            state.qd = v0 + (a1 + a2 * two + a3 * two + a4) * sixth;
        }
    }
    Ok(())
}
