//! Inverse dynamics with the drive terms, equation (1) of the paper:
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q) + fc sign(q̇) + fv q̇`, plus the drives' constant torque
//! offsets `τ0` when the model has them.

use nalgebra::SVector;

use crate::model::Model;
use crate::rnea::rnea;
use crate::{Real, Workspace};

/// The drive torque beyond the rigid body, `τ0 + fc sign(q̇) + fv q̇`, of every joint: the
/// constant offset [`Model::torque_offsets`] (zero unless set) and the friction, with
/// `sign(0) = 0`.
pub fn friction_torque<T: Real, const N: usize>(
    model: &Model<T, N>,
    qd: &SVector<T, N>,
) -> SVector<T, N> {
    SVector::from_fn(|i, _| {
        let d = &model.joint(i).drive;
        model.torque_offsets()[i] + d.coulomb * qd[i].sign_or_zero() + d.viscous * qd[i]
    })
}

/// Equation (1): RNEA (armature included) plus Coulomb and viscous friction (and the torque
/// offsets).
pub fn inverse_dynamics<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
) -> SVector<T, N> {
    rnea(model, ws, q, qd, qdd) + friction_torque(model, qd)
}
