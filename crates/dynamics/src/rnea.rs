//! Inverse dynamics by the recursive Newton–Euler algorithm (paper eq. 27–35, with the inertia
//! about each joint origin so the same recursion serves the regressor):
//! `τ = M(q) q̈ + C(q, q̇) q̇ + G(q)`, armature included on the diagonal of M, no friction.

use nalgebra::SVector;

use crate::kinematics::{body_motion, joint_placements};
use crate::model::{JointKind, Model};
use crate::spatial::{cross, dot, rotate};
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
    body_wrenches(model, ws);
    joint_torques_from_forces(model, ws, qdd)
}

/// Newton and Euler about each body's origin, from the accelerations in `ws`:
/// `f = m a + ω̇×h + ω×(ω×h)`, `n = I ω̇ + ω×(I ω) + h×a`.
#[inline(always)]
pub(crate) fn body_wrenches<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
) {
    for i in 0..N {
        let b = &model.joint(i).body;
        let (w, dw, a) = (&ws.omega[i], &ws.omega_dot[i], &ws.accel[i]);
        let h = &b.first_moment;
        ws.force[i] = a * b.mass + cross(dw, h) + cross(w, &cross(w, h));
        ws.moment[i] = rotate(&b.inertia, dw) + cross(w, &rotate(&b.inertia, w)) + cross(h, a);
    }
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
            JointKind::Revolute => dot(&joint.axis, &n),
            JointKind::Prismatic => dot(&joint.axis, &f),
        } + joint.drive.armature * qdd[i];
        if i > 0 {
            let e = ws.rotation[i].of(joint);
            let f_parent = e.apply(&f);
            let n_parent = e.apply(&n) + cross(&ws.translation[i], &f_parent);
            ws.force[i - 1] += f_parent;
            ws.moment[i - 1] += n_parent;
        }
    }
    tau
}
