//! Forward dynamics: the joint accelerations that torques `τ` produce, by the composite-rigid-
//! body mass matrix and a Cholesky solve. For the six- and seven-joint arms zerog targets this
//! is cheaper than the articulated-body algorithm (BENCHMARKS.md has the numbers).

use nalgebra::SVector;

use crate::kinematics::{body_motion, joint_angles, store_placements};
use crate::mass_matrix::mass_matrix_from_angles;
use crate::model::Model;
use crate::rnea::{body_wrenches, joint_torques_from_forces};
use crate::{Real, Workspace};

/// Why a dynamics algorithm has no answer.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DynamicsError {
    /// The mass matrix is not positive definite at this configuration (a physically
    /// inconsistent model, e.g. identified parameters with a negative inertia, or non-finite
    /// input).
    MassMatrixNotPositiveDefinite,
    /// The result is NaN or infinite although every input was finite: a velocity,
    /// acceleration or torque so large that the arithmetic overflowed `f64`/`f32`.
    /// [`forward_dynamics`] returns it; the other algorithms return plain values (they are
    /// the servo path, which never branches on its data), and a caller that takes numbers from
    /// outside checks their results for it, as the Python bindings do.
    NonFiniteResult,
}

impl core::fmt::Display for DynamicsError {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        match self {
            DynamicsError::MassMatrixNotPositiveDefinite => write!(
                f,
                "the mass matrix is not positive definite at this state: the model is not physically consistent or the state is not finite"
            ),
            DynamicsError::NonFiniteResult => write!(
                f,
                "the result is not finite although the inputs are: the state is so large that the arithmetic overflowed (expected velocities, accelerations and torques of a physical arm)"
            ),
        }
    }
}

/// So `?` carries it into `Box<dyn Error>` and error-chaining libraries (`core::error`: no
/// std needed).
impl core::error::Error for DynamicsError {}

/// `q̈ = M(q)⁻¹ (τ − C(q, q̇) q̇ − G(q))`, the inverse of [`rnea`](crate::rnea) (no friction:
/// subtract it from `tau` first, as [`simulate`](crate::simulate) does).
pub fn forward_dynamics<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    tau: &SVector<T, N>,
) -> Result<SVector<T, N>, DynamicsError> {
    // The mass matrix first, while the joint angles are still a value in registers (see
    // `joint_angles`); then the same angles go into the workspace for the bias pass.
    let angles = joint_angles(model, q);
    let m = mass_matrix_from_angles(model, &angles, q);
    store_placements(model, ws, &angles, q);
    let zero = SVector::<T, N>::zeros();
    // Bias torques C q̇ + G: Newton–Euler with q̈ = 0, on the placements just stored.
    body_motion(model, ws, qd, &zero);
    body_wrenches(model, ws);
    let bias = joint_torques_from_forces(model, ws, &zero);
    let rhs = tau - bias;
    match m.cholesky() {
        Some(chol) => {
            let qdd = chol.solve(&rhs);
            if qdd.iter().all(|x| x.is_finite()) {
                Ok(qdd)
            } else {
                // The factorisation succeeded, so M is positive definite: the overflow is in
                // the state or the torques.
                Err(DynamicsError::NonFiniteResult)
            }
        }
        None => Err(DynamicsError::MassMatrixNotPositiveDefinite),
    }
}
