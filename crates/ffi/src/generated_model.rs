//! The model the build script generated from the URDF (see `build.rs`), and the model with the
//! caller's identified parameters on the URDF's kinematics.

use core::mem::MaybeUninit;

use zerog_dynamics::nalgebra::{Matrix3, Vector3};
use zerog_dynamics::{
    BodyInertia, Drive, Joint, JointKind, JointLimits, Model, ModelError, Parameters, Real,
};

use crate::dimensions::{ZEROG_DOF, ZEROG_PARAMETERS_PER_LINK};

/// One joint and its body, as plain constants (nalgebra's constructors are not `const`).
pub(crate) struct JointData {
    prismatic: bool,
    continuous: bool,
    axis: [f64; 3],
    /// Row-major.
    rotation: [[f64; 3]; 3],
    translation: [f64; 3],
    lower: f64,
    upper: f64,
    velocity: Option<f64>,
    effort: Option<f64>,
    armature: f64,
    coulomb: f64,
    viscous: f64,
    mass: f64,
    first_moment: [f64; 3],
    /// Row-major, about the joint frame's origin.
    inertia: [[f64; 3]; 3],
}

include!(concat!(env!("OUT_DIR"), "/generated_model.rs"));

/// The length of a C caller's parameter array.
const PARAMETER_COUNT: usize = ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF;

fn vector<T: Real>(v: &[f64; 3]) -> Vector3<T> {
    Vector3::new(T::lit(v[0]), T::lit(v[1]), T::lit(v[2]))
}

fn matrix<T: Real>(rows: &[[f64; 3]; 3]) -> Matrix3<T> {
    let r = |i: usize, j: usize| T::lit(rows[i][j]);
    Matrix3::new(
        r(0, 0),
        r(0, 1),
        r(0, 2),
        r(1, 0),
        r(1, 1),
        r(1, 2),
        r(2, 0),
        r(2, 1),
        r(2, 2),
    )
}

impl JointData {
    /// The joint in `T`, each constant rounded once (as `Model::cast` rounds).
    fn joint<T: Real>(&self) -> Joint<T> {
        let lit = T::lit;
        Joint {
            kind: if self.prismatic {
                JointKind::Prismatic
            } else {
                JointKind::Revolute
            },
            continuous: self.continuous,
            axis: vector(&self.axis),
            rotation: matrix(&self.rotation),
            translation: vector(&self.translation),
            limits: JointLimits {
                lower: lit(self.lower),
                upper: lit(self.upper),
                velocity: self.velocity.map(lit),
                effort: self.effort.map(lit),
            },
            drive: Drive {
                armature: lit(self.armature),
                coulomb: lit(self.coulomb),
                viscous: lit(self.viscous),
            },
            body: BodyInertia {
                mass: lit(self.mass),
                first_moment: vector(&self.first_moment),
                inertia: matrix(&self.inertia),
            },
        }
    }
}

/// The generated model in scalar `T`. Every constant is rounded to `T` once, so this equals
/// what the URDF loader's `RobotDescription::to_model::<T>` makes (built in `f64`, then
/// cast; a test checks both scalars), without `f64` arithmetic on an `f32`-only FPU.
pub fn generated_model<T: Real>() -> Result<Model<T, ZEROG_DOF>, ModelError> {
    Model::new(
        core::array::from_fn(|i| JOINTS[i].joint()),
        generated_gravity(),
    )
}

/// The URDF's gravity in `T`.
pub(crate) fn generated_gravity<T: Real>() -> Vector3<T> {
    vector(&GRAVITY)
}

/// The generated kinematics with `parameters` (13 per link, link by link, the order of
/// docs/ARCHITECTURE.md, "Conventions": typically identified ones) and `gravity` [m/s²] in the base frame. The joints
/// are built with the parameters in place and checked once (a firmware's init stack is small:
/// no second model is made to be overwritten).
pub fn model_with_parameters<T: Real>(
    parameters: &[T; ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF],
    gravity: &[T; 3],
) -> Result<Model<T, ZEROG_DOF>, ModelError> {
    let mut p = Parameters::<T, ZEROG_DOF>::default();
    p.as_mut_slice().copy_from_slice(parameters);
    let joints = core::array::from_fn(|i| joint_with_parameters(i, &p));
    Model::new(joints, Vector3::new(gravity[0], gravity[1], gravity[2]))
}

/// Generated joint `i` with link `i`'s parameters of `p`: what [`model_with_parameters`] and
/// the C ABI's [`write_joints_with_parameters`] build, so both make the same model.
#[inline(always)]
fn joint_with_parameters<T: Real>(i: usize, p: &Parameters<T, ZEROG_DOF>) -> Joint<T> {
    let (body, drive) = p.link(i);
    Joint {
        body,
        drive,
        ..JOINTS[i].joint()
    }
}

/// Writes the generated joints with the `ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF` parameters
/// at `parameters` (the C caller's array: copied once into the parameter vector, and only
/// read during that copy) into `joints`, one by one. For the C ABI's init: not inlined, so
/// its parameter vector and the joints' conversion temporaries are on the stack only while it
/// runs, not also during `Model::new`; an out-parameter, not a return value, so the joints
/// are not built in a temporary and then copied.
///
/// # Safety
/// `parameters` is non-null, aligned and points to that many readable values.
#[inline(never)]
pub(crate) unsafe fn write_joints_with_parameters<T: Real>(
    joints: &mut MaybeUninit<[Joint<T>; ZEROG_DOF]>,
    parameters: *const T,
) {
    let mut p = Parameters::<T, ZEROG_DOF>::default();
    // SAFETY: the caller's contract; the slice lives for this copy only.
    let source = unsafe { core::slice::from_raw_parts(parameters, PARAMETER_COUNT) };
    p.as_mut_slice().copy_from_slice(source);
    let first = joints.as_mut_ptr().cast::<Joint<T>>();
    for i in 0..ZEROG_DOF {
        // SAFETY: `i` is within the array.
        unsafe { first.add(i).write(joint_with_parameters(i, &p)) };
    }
}

/// Writes the generated joints with the URDF's parameters into `joints`, as
/// [`write_joints_with_parameters`] does for [`generated_model`]'s joints.
#[inline(never)]
pub(crate) fn write_generated_joints<T: Real>(joints: &mut MaybeUninit<[Joint<T>; ZEROG_DOF]>) {
    let first = joints.as_mut_ptr().cast::<Joint<T>>();
    for (i, joint) in JOINTS.iter().enumerate() {
        // SAFETY: `i` is within the array (JOINTS has ZEROG_DOF entries).
        unsafe { first.add(i).write(joint.joint()) };
    }
}
