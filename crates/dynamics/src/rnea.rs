//! Inverse dynamics by the recursive Newton–Euler algorithm (paper eq. 27–35, with the inertia
//! about each joint origin so the same recursion serves the regressor):
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)`, armature included on the diagonal of M, no friction.

use nalgebra::SVector;

use crate::kinematics::{body_motion, joint_placements};
use crate::model::{JointKind, Model};
use crate::{Real, Workspace};

/// `M(q) q̈ + C(q, q̇) q̇ + G(q)`: the joint torques that produce `qdd` at state (`q`, `qd`),
/// without friction.
pub fn rnea<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
) -> SVector<T, N> {
    joint_placements(model, ws, q);
    body_motion(model, ws, qd, qdd);
    for i in 0..N {
        let b = &model.joint(i).body;
        let (w, dw, a) = (&ws.omega[i], &ws.omega_dot[i], &ws.accel[i]);
        let h = &b.first_moment;
        // Newton and Euler about the body origin: f = m a + ω̇×h + ω×(ω×h),
        // n = I ω̇ + ω×(I ω) + h×a.
        ws.force[i] = a * b.mass + dw.cross(h) + w.cross(&w.cross(h));
        ws.moment[i] = b.inertia * dw + w.cross(&(b.inertia * w)) + h.cross(a);
    }
    joint_torques_from_forces(model, ws, qdd)
}

/// The inward pass (eq. 33–35): accumulates each body's wrench into its parent and projects it
/// on the joint axis, adding the armature term `Ia q̈`.
#[inline(always)]
pub(crate) fn joint_torques_from_forces<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    qdd: &SVector<T, N>,
) -> SVector<T, N> {
    let mut tau = SVector::<T, N>::zeros();
    for i in (0..N).rev() {
        let joint = model.joint(i);
        let (f, n) = (ws.force[i], ws.moment[i]);
        tau[i] = match joint.kind {
            JointKind::Revolute => joint.axis.dot(&n),
            JointKind::Prismatic => joint.axis.dot(&f),
        } + joint.drive.armature * qdd[i];
        if i > 0 {
            let f_parent = ws.rotation[i] * f;
            let n_parent = ws.rotation[i] * n + ws.translation[i].cross(&f_parent);
            ws.force[i - 1] += f_parent;
            ws.moment[i - 1] += n_parent;
        }
    }
    tau
}
