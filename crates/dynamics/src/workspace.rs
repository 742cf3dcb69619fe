//! Scratch memory for the algorithms (the Pinocchio `Data` idea): fixed-size arrays, created
//! once, overwritten by every call, so no algorithm allocates.

use nalgebra::{Matrix3, Vector3};

use crate::Real;
use crate::joint_rotation::JointAngle;

/// Per-joint scratch space for a chain of `N` joints.
#[derive(Clone, Debug)]
pub struct Workspace<T: Real, const N: usize> {
    /// Orientation of body `i` in body `i − 1` (the base for `i = 0`) at the current `q`: its
    /// angle part, completed by joint `i` of the model (`JointAngle::of`).
    pub(crate) rotation: [JointAngle<T>; N],
    /// Origin of body `i` in body `i − 1` at the current `q`.
    pub(crate) translation: [Vector3<T>; N],
    /// Angular velocity of body `i`, in its own frame.
    pub(crate) omega: [Vector3<T>; N],
    /// Angular acceleration of body `i`, in its own frame.
    pub(crate) omega_dot: [Vector3<T>; N],
    /// Linear acceleration of body `i`'s origin, gravity included, in its own frame.
    pub(crate) accel: [Vector3<T>; N],
    /// Force transmitted from body `i − 1` to body `i`, in body `i`'s frame.
    pub(crate) force: [Vector3<T>; N],
    /// Moment about body `i`'s origin transmitted from body `i − 1`, in body `i`'s frame.
    pub(crate) moment: [Vector3<T>; N],
    /// Orientation of body `i` in the base frame.
    pub(crate) world_rotation: [Matrix3<T>; N],
    /// Origin of body `i` in the base frame.
    pub(crate) world_translation: [Vector3<T>; N],
}

impl<T: Real, const N: usize> Default for Workspace<T, N> {
    fn default() -> Self {
        Self::new()
    }
}

impl<T: Real, const N: usize> Workspace<T, N> {
    /// A fresh workspace.
    pub fn new() -> Self {
        let v = Vector3::zeros();
        let m = Matrix3::zeros();
        Self {
            rotation: [JointAngle::identity(); N],
            translation: [v; N],
            omega: [v; N],
            omega_dot: [v; N],
            accel: [v; N],
            force: [v; N],
            moment: [v; N],
            world_rotation: [m; N],
            world_translation: [v; N],
        }
    }
}
