//! The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm, armature on the
//! diagonal.

use nalgebra::{SMatrix, SVector, Vector3};

use crate::kinematics::joint_placements;
use crate::model::{JointKind, Model};
use crate::spatial::{cross, dot, rotate};
use crate::{Real, Workspace};

/// `M(q)`, symmetric positive definite for a physically consistent model.
pub fn mass_matrix<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    joint_placements(model, ws, q);
    mass_matrix_from_placements(model, ws)
}

/// CRBA on placements already in `ws` (forward dynamics shares them with its bias pass).
pub(crate) fn mass_matrix_from_placements<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
) -> SMatrix<T, N, N> {
    // Composite inertias, tip to base, each in its own body frame.
    for i in (0..N).rev() {
        let mut c = model.joint(i).body;
        if i + 1 < N {
            let child = ws.composite[i + 1].transformed_by_joint(
                &ws.rotation[i + 1],
                model.joint(i + 1),
                &ws.translation[i + 1],
            );
            c = c.added(&child);
        }
        ws.composite[i] = c;
    }
    let mut m = SMatrix::<T, N, N>::zeros();
    for i in 0..N {
        let joint = model.joint(i);
        let c = &ws.composite[i];
        let s = &joint.axis;
        // The spatial force Ic·Sᵢ, at body i's origin: for a unit rotation about s,
        // f = s × h, n = I s; for a unit translation along s, f = m s, n = h × s.
        let (mut f, mut n): (Vector3<T>, Vector3<T>) = match joint.kind {
            JointKind::Revolute => (cross(s, &c.first_moment), rotate(&c.inertia, s)),
            JointKind::Prismatic => (s * c.mass, c.first_moment.cross(s)),
        };
        m[(i, i)] = project(joint.kind, s, &f, &n) + joint.drive.armature;
        // Carry the force inward and project it on every ancestor's axis.
        for j in (0..i).rev() {
            let e = &ws.rotation[j + 1];
            let r = &ws.translation[j + 1];
            let next = model.joint(j + 1);
            f = e.apply(&next.rotation, &next.axis, &f);
            n = e.apply(&next.rotation, &next.axis, &n) + cross(r, &f);
            let ancestor = model.joint(j);
            let v = project(ancestor.kind, &ancestor.axis, &f, &n);
            m[(i, j)] = v;
            m[(j, i)] = v;
        }
    }
    m
}

#[inline(always)]
fn project<T: Real>(kind: JointKind, axis: &Vector3<T>, f: &Vector3<T>, n: &Vector3<T>) -> T {
    match kind {
        JointKind::Revolute => dot(axis, n),
        JointKind::Prismatic => dot(axis, f),
    }
}
