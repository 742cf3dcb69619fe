//! Joint placements: where each body sits relative to its parent at configuration `q`. Every
//! recursion starts here.

use nalgebra::{SVector, Vector3};

use crate::joint_rotation::JointAngle;
use crate::model::{Joint, JointKind, Model};
use crate::spatial::{cross, rotate};
use crate::{Real, Workspace};

/// The angle part of every body's orientation in its parent at `q` (body `i` in body `i − 1`,
/// the base for `i = 0`), as a value: a sweep that reads them right away (the mass matrix) keeps them in
/// registers instead of reading back what was just stored in a [`Workspace`], possibly in
/// other widths than it was stored (see `pair` for what that cost).
#[inline(always)]
pub(crate) fn joint_angles<T: Real, const N: usize>(
    model: &Model<T, N>,
    q: &SVector<T, N>,
) -> [JointAngle<T>; N] {
    // Every angle at once, prismatic coordinates too (their values go unused): the angles
    // share vector instructions, which costs less than skipping a few.
    let offsets = model.angle_offsets();
    let angles: [T; N] = core::array::from_fn(|i| q[i] + offsets[i]);
    let (sin, cos) = T::joint_sin_cos_all(&angles);
    core::array::from_fn(|i| {
        let shape = model.shape(i);
        match model.joint(i).kind {
            JointKind::Revolute => {
                JointAngle::revolute(shape.skip_fixed_rotation, shape.axis_kind, sin[i], cos[i])
            }
            JointKind::Prismatic => JointAngle::prismatic(shape.skip_fixed_rotation),
        }
    })
}

/// Body `i`'s origin in its parent at coordinate `qi`: the joint's fixed offset, plus the
/// travel along its axis for a prismatic joint.
#[inline(always)]
pub(crate) fn joint_origin<T: Real>(joint: &Joint<T>, qi: T) -> Vector3<T> {
    match joint.kind {
        JointKind::Revolute => joint.translation,
        JointKind::Prismatic => joint.translation + rotate(&joint.rotation, &(joint.axis * qi)),
    }
}

/// Fills `ws.rotation[i]` and `ws.translation[i]`: the pose of body `i` in body `i − 1`.
#[inline(always)]
pub(crate) fn joint_placements<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
) {
    store_placements(model, ws, &joint_angles(model, q), q);
}

/// [`joint_placements`] with the joint angles at `q` already computed.
#[inline(always)]
pub(crate) fn store_placements<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    angles: &[JointAngle<T>; N],
    q: &SVector<T, N>,
) {
    ws.rotation = *angles;
    for i in 0..N {
        ws.translation[i] = joint_origin(model.joint(i), q[i]);
    }
}

/// Fills `ws.world_rotation[i]` and `ws.world_translation[i]` from the joint placements.
#[inline(always)]
pub(crate) fn world_placements<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
) {
    let mut rotation = nalgebra::Matrix3::identity();
    let mut origin = Vector3::zeros();
    for i in 0..N {
        origin += rotate(&rotation, &ws.translation[i]);
        // R E, row by row: each row r of R becomes (Eᵀ rᵀ)ᵀ. nalgebra stores R by columns,
        // which is its three rows stored by component, as `apply_transpose_columns` takes them;
        // for an axis-aligned joint that is 18 operations instead of the product's 45.
        ws.rotation[i]
            .of(model.joint(i))
            .apply_transpose_columns(&mut rotation.data.0, 0..3);
        ws.world_rotation[i] = rotation;
        ws.world_translation[i] = origin;
    }
}

/// Forward kinematics: the pose of every body in the base frame at `q`, as (rotation, origin).
pub fn body_poses<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
) -> [(nalgebra::Matrix3<T>, Vector3<T>); N] {
    joint_placements(model, ws, q);
    world_placements(model, ws);
    core::array::from_fn(|i| (ws.world_rotation[i], ws.world_translation[i]))
}

/// The outward pass of Newton–Euler (paper eq. 27–29): angular velocity, angular acceleration
/// and the linear acceleration of each body's origin, in the body's own frame, for joint rates
/// `qd` and accelerations `qdd`. Gravity enters as an upward acceleration of the base, so the
/// accelerations include it. Requires [`joint_placements`] first.
#[inline(always)]
pub(crate) fn body_motion<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    qd: &SVector<T, N>,
    qdd: &SVector<T, N>,
) {
    let two = T::one() + T::one();
    let mut omega = Vector3::zeros();
    let mut omega_dot = Vector3::zeros();
    let mut accel = -model.gravity();
    for i in 0..N {
        let joint = model.joint(i);
        let e = ws.rotation[i].of(joint);
        let r = &ws.translation[i];
        // Acceleration of this body's origin, still in the parent's axes.
        let accel_parent = accel + omega_dot.cross(r) + cross(&omega, &omega.cross(r));
        let omega_in = e.apply_transpose(&omega);
        let omega_dot_in = e.apply_transpose(&omega_dot);
        let accel_in = e.apply_transpose(&accel_parent);
        let axis = &joint.axis;
        match joint.kind {
            JointKind::Revolute => {
                let spin = axis * qd[i];
                omega = omega_in + spin;
                omega_dot = omega_dot_in + cross(&omega_in, &spin) + axis * qdd[i];
                accel = accel_in;
            }
            JointKind::Prismatic => {
                omega = omega_in;
                omega_dot = omega_dot_in;
                accel = accel_in + cross(&omega_in, &(axis * qd[i])) * two + axis * qdd[i];
            }
        }
        ws.omega[i] = omega;
        ws.omega_dot[i] = omega_dot;
        ws.accel[i] = accel;
    }
}
