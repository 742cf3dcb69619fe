//! Mechanical energy of the arm, for checking integrators and controllers.

use nalgebra::SVector;

use crate::kinematics::{joint_placements, world_placements};
use crate::mass_matrix::mass_matrix;
use crate::model::Model;
use crate::spatial::dot;
use crate::{Real, Workspace};

/// Kinetic energy `½ q̇ᵀ M(q) q̇` (the armature's rotor energy included). No workspace, as
/// [`mass_matrix`](crate::mass_matrix).
pub fn kinetic_energy<T: Real, const N: usize>(
    model: &Model<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
) -> T {
    let m = mass_matrix(model, q);
    (qd.transpose() * m * qd)[(0, 0)] * T::lit(0.5)
}

/// Potential energy in the model's gravity field, zero at the base origin: `−Σ m_b g·c_b`.
pub fn potential_energy<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
) -> T {
    joint_placements(model, ws, q);
    world_placements(model, ws);
    let g = model.gravity();
    let mut v = T::zero();
    for i in 0..N {
        let b = &model.joint(i).body;
        // m·c in the base frame is R h + m p.
        let moment = ws.world_rotation[i] * b.first_moment + ws.world_translation[i] * b.mass;
        v -= dot(g, &moment);
    }
    v
}
