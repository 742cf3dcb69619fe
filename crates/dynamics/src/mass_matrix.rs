//! The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm, armature on the
//! diagonal.

use nalgebra::{ArrayStorage, SMatrix, SVector, Vector3};

use crate::inertia::BodyInertia;
use crate::kinematics::joint_placements;
use crate::model::{JointKind, Model};
use crate::spatial::cross;
use crate::unroll::for_each_body_tip_to_base;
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
///
/// One sweep from the tip to the base. At body `i` the composite inertia of bodies `i..N` gives
/// the force column `Ic·Sᵢ`; every column started so far (`i..N`) is projected on `Sᵢ` (row `i`
/// of the lower triangle), then those columns and the composite move one joint inward
/// together. The columns are kept by component (`f[0][k]` is `f.x` of column `k`), so each
/// joint's rotation kind is dispatched once per step rather than once per entry, and the
/// columns, which do not depend on each other, interleave and vectorise instead of each
/// walking its own chain. The sweep is unrolled (`for_each_body_tip_to_base!`), so each body's
/// column loops have a fixed length and columns not yet started cost nothing; which columns
/// are worked on depends on the body only, never on `q`.
// The last unrolled copy's update of `outer` has no reader (the lint sees every copy).
#[allow(unused_assignments)]
pub(crate) fn mass_matrix_from_placements<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
) -> SMatrix<T, N, N> {
    // M by columns (nalgebra's storage order), filled as plain arrays: no bounds checks.
    let mut lower = [[T::zero(); N]; N];
    // Force and moment (about the current body's origin) of every column, in its axes.
    let mut f = [[T::zero(); N]; 3];
    let mut n = [[T::zero(); N]; 3];
    // The composite of the bodies beyond the current one, already in its frame.
    let mut outer = BodyInertia::zero();
    for_each_body_tip_to_base!(N, i => {
        let joint = model.joint(i);
        let axis_kind = model.shape(i).axis_kind;
        let c = joint.body.added(&outer);
        let s = &joint.axis;
        // The spatial force Ic·Sᵢ, at body i's origin: for a unit rotation about s,
        // f = s × h, n = I s; for a unit translation along s, f = m s, n = h × s.
        let (fi, ni): (Vector3<T>, Vector3<T>) = match joint.kind {
            JointKind::Revolute => (
                cross(s, &c.first_moment),
                axis_kind.matrix_times(&c.inertia, s),
            ),
            JointKind::Prismatic => (s * c.mass, c.first_moment.cross(s)),
        };
        for a in 0..3 {
            f[a][i] = fi[a];
            n[a][i] = ni[a];
        }
        // Sᵢ · (force column k) for every started column k ≥ i, into column i (M is
        // symmetric); rows above i stay zero there and are overwritten by the mirror below.
        let p = match joint.kind {
            JointKind::Revolute => &n,
            JointKind::Prismatic => &f,
        };
        axis_kind.dot_columns(s, p, i, &mut lower[i]);
        lower[i][i] += joint.drive.armature;
        if i > 0 {
            let e = &ws.rotation[i];
            let r = &ws.translation[i];
            e.apply_columns(&joint.rotation, &joint.axis, &mut f, i..N);
            e.apply_columns(&joint.rotation, &joint.axis, &mut n, i..N);
            for k in i..N {
                // n += r × f, as `cross` writes it.
                n[0][k] += r.y * f[2][k] - r.z * f[1][k];
                n[1][k] += r.z * f[0][k] - r.x * f[2][k];
                n[2][k] += r.x * f[1][k] - r.y * f[0][k];
            }
            outer = c.transformed_by_joint(e, joint, r);
        }
    });
    for j in 0..N {
        for k in j + 1..N {
            lower[k][j] = lower[j][k];
        }
    }
    SMatrix::from_array_storage(ArrayStorage(lower))
}
