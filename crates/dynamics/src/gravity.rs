//! The gravity torque `G(q)`: what the joints must hold to keep the arm still.

use nalgebra::{SVector, Vector3};

use crate::kinematics::joint_placements;
use crate::model::Model;
use crate::rnea::joint_torques_from_forces;
use crate::spatial::cross;
use crate::{Real, Workspace};

/// `G(q)`, the torque that balances gravity at rest (zero when the model's gravity is zero);
/// the drives' constant torque offsets are not in it ([`crate::friction_torque`] has them).
pub fn gravity_torque<T: Real, const N: usize>(
    model: &Model<T, N>,
    ws: &mut Workspace<T, N>,
    q: &SVector<T, N>,
) -> SVector<T, N> {
    joint_placements(model, ws, q);
    // At rest only the base's upward acceleration −g propagates: no velocity products.
    let mut accel: Vector3<T> = -model.gravity();
    for i in 0..N {
        let joint = model.joint(i);
        accel = ws.rotation[i].of(joint).apply_transpose(&accel);
        let b = &joint.body;
        ws.force[i] = accel * b.mass;
        ws.moment[i] = cross(&b.first_moment, &accel);
    }
    joint_torques_from_forces(model, ws, &SVector::zeros())
}
