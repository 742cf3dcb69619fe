//! The joint-space mass matrix `M(q)` by the composite-rigid-body algorithm, armature on the
//! diagonal.

use nalgebra::{ArrayStorage, SMatrix, SVector, Vector3};

use crate::Real;
use crate::force_columns::ForceColumns;
use crate::inertia::BodyInertia;
use crate::joint_rotation::JointAngle;
use crate::kinematics::{joint_angles, joint_origin};
use crate::model::{JointKind, Model};
use crate::spatial::cross;
use crate::unroll::for_each_body_tip_to_base;

/// `M(q)`, symmetric positive definite for a physically consistent model. No workspace: the
/// joint rotations stay a local value (see `joint_angles`) and nothing else is kept.
pub fn mass_matrix<T: Real, const N: usize>(
    model: &Model<T, N>,
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    mass_matrix_from_angles(model, &joint_angles(model, q), q)
}

/// CRBA at `q` with the joint angles already computed there (forward dynamics shares them
/// with its bias pass), the force columns kept where the scalar keeps them best
/// ([`Real::ForceColumns`]).
pub(crate) fn mass_matrix_from_angles<T: Real, const N: usize>(
    model: &Model<T, N>,
    angles: &[JointAngle<T>; N],
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    crba_sweep::<T, T::ForceColumns<N>, N>(model, angles, q)
}

/// One sweep from the tip to the base. At body `i` the composite inertia of bodies `i..N` gives
/// the force column `Ic·Sᵢ`; every column started so far (`i..N`) is projected on `Sᵢ` (row `i`
/// of the lower triangle), then those columns and the composite move one joint inward
/// together. The columns are dispatched on each joint's rotation kind once per step rather
/// than once per entry, and, being independent of each other, interleave and vectorise
/// (`force_columns`, which keeps them in `C`). The sweep is unrolled
/// (`for_each_body_tip_to_base!`), so each body's column loops have a fixed length and
/// columns not yet started cost nothing; which columns are worked on depends on the body
/// only, never on `q`.
// The last unrolled copy's update of `outer` has no reader (the lint sees every copy).
#[allow(unused_assignments)]
#[inline(always)]
fn crba_sweep<T: Real, C: ForceColumns<T, N>, const N: usize>(
    model: &Model<T, N>,
    angles: &[JointAngle<T>; N],
    q: &SVector<T, N>,
) -> SMatrix<T, N, N> {
    // M by columns (nalgebra's storage order), filled as plain arrays: no bounds checks.
    let mut lower = [[T::zero(); N]; N];
    let mut columns = C::none_started();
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
        columns.start(i, &fi, &ni);
        // Sᵢ · (force column k) for every started column k ≥ i, into column i (M is
        // symmetric); rows above i stay zero there and are overwritten by the mirror below.
        columns.project(i, joint.kind, axis_kind, s, &mut lower[i]);
        lower[i][i] += joint.drive.armature;
        if i > 0 {
            let e = angles[i].of(joint);
            let mut step = |r: &Vector3<T>| {
                columns.move_to_parent(i, &e, r);
                c.transformed_by_joint(&e, r)
            };
            // The same step either way; the first branch tells the compiler that the joint
            // turns in a coordinate plane (a revolute joint, origin fixed: read from the model
            // rather than a stored copy), so every dispatch on the rotation kind inside folds.
            outer = if e.coordinate_plane().is_some() {
                step(&joint.translation)
            } else {
                core::hint::cold_path();
                step(&joint_origin(joint, q[i]))
            };
        }
    });
    for j in 0..N {
        for k in j + 1..N {
            lower[k][j] = lower[j][k];
        }
    }
    SMatrix::from_array_storage(ArrayStorage(lower))
}

#[cfg(all(test, feature = "std", target_arch = "x86_64", target_feature = "sse2"))]
mod tests {
    extern crate std;

    use super::*;
    use crate::force_columns::{ComponentColumns, PairedColumns};
    use crate::{ChainSelection, RobotDescription};

    /// A fixture robot's chain from `base` to `tip`, as the Pinocchio fixtures choose it.
    fn fixture<const N: usize>(name: &str, base: &str, tip: &str) -> Model<f64, N> {
        let path = std::format!(
            "{}/tests/fixtures/urdf/{name}.urdf",
            env!("CARGO_MANIFEST_DIR")
        );
        let selection = ChainSelection {
            base: Some(base),
            tip: Some(tip),
        };
        RobotDescription::from_urdf_file(path, &selection)
            .unwrap()
            .to_model()
            .unwrap()
    }

    /// `M` with `f64`'s paired columns and with the component columns `f32` uses, at random
    /// configurations; returns the largest difference relative to the largest entry.
    fn paired_against_component<const N: usize>(model: &Model<f64, N>, exact: bool) -> f64 {
        let mut seed = 0x2545_F491_4F6C_DD1Du64;
        let mut worst: f64 = 0.0;
        for _ in 0..200 {
            let q = SVector::<f64, N>::from_fn(|_, _| {
                seed ^= seed << 13;
                seed ^= seed >> 7;
                seed ^= seed << 17;
                (seed >> 11) as f64 / (1u64 << 53) as f64 * 12.0 - 6.0
            });
            let angles = joint_angles(model, &q);
            let paired = crba_sweep::<f64, PairedColumns<N>, N>(model, &angles, &q);
            let component = crba_sweep::<f64, ComponentColumns<f64, N>, N>(model, &angles, &q);
            if exact {
                for (a, b) in paired.iter().zip(component.iter()) {
                    assert_eq!(a.to_bits(), b.to_bits(), "{paired} vs {component}");
                }
            }
            worst = worst.max((paired - component).amax() / component.amax());
        }
        worst
    }

    #[test]
    fn paired_columns_equal_component_columns_bit_for_bit_on_coordinate_axis_joints() {
        // Every joint of these turns about a coordinate axis on an un-rotated origin (the
        // UR arms' rotated origins fold into angle offsets), where both stores run the same
        // operations in the same order.
        paired_against_component(&Model::<f64, 6>::default_robot(), true);
        paired_against_component(&fixture::<6>("ur5", "world", "tool0"), true);
        paired_against_component(&fixture::<6>("ur10", "world", "tool0"), true);
    }

    #[test]
    fn paired_columns_match_component_columns_on_any_joint() {
        // Prismatic joints, unaligned axes, rotated origins, and odd chain lengths (the last
        // pair half used). The pairs apply those joints' rotations as matrices, the component
        // store as a turn then a fixed rotation: each column entry differs by a few roundings
        // per body (≤ 7 bodies), far below 1e-13 of M's largest entry.
        assert!(
            paired_against_component(&fixture::<7>("synthetic7", "base_link", "tool"), false)
                < 1e-13
        );
        assert!(
            paired_against_component(&fixture::<7>("panda", "panda_link0", "panda_hand"), false)
                < 1e-13
        );
        assert!(paired_against_component(&fixture::<5>("so100", "base", "gripper"), false) < 1e-13);
    }
}
