//! The model object of the C ABI: the generated URDF kinematics with the URDF's or the caller's
//! parameters, and a workspace, so C can also evaluate the dynamics directly (equation 1 and
//! the gravity torque) without a controller.

use core::mem::MaybeUninit;

use zerog_dynamics::nalgebra::Vector3;
use zerog_dynamics::{Joint, Model, ModelError, Real, Workspace, gravity_torque, inverse_dynamics};

use crate::dimensions::ZEROG_DOF;
use crate::generated_abi::{ZerogModelF32, ZerogModelF64};
use crate::generated_model::{
    generated_gravity, write_generated_joints, write_joints_with_parameters,
};
use crate::pointer::{check, read_vector, write_vector};
use crate::status::{ZerogStatus, status_of};
use crate::storage::{Opaque, initialise_from, value_mut};

/// What a model storage holds.
#[derive(Clone, Debug)]
pub struct FfiModel<T: Real, const N: usize = ZEROG_DOF> {
    /// The model controllers copy at their init.
    pub model: Model<T, N>,
    workspace: Workspace<T, N>,
}

impl<T: Real, const N: usize> FfiModel<T, N> {
    /// The model with a fresh workspace.
    pub fn new(model: Model<T, N>) -> Self {
        Self {
            model,
            workspace: Workspace::new(),
        }
    }

    /// Moves `model` into `value` and gives it a fresh workspace, field by field (no
    /// temporary of the whole object on the stack). For [`initialise_from`]: `model` may lie
    /// inside `value`'s bytes (it is moved before the workspace is written).
    ///
    /// # Safety
    /// `model` points to a complete model, `value` is valid for writes.
    unsafe fn place(model: *const Model<T, N>, value: *mut Self) {
        // SAFETY: the caller's contract; `copy` is a memmove, so an overlap is allowed.
        unsafe {
            core::ptr::copy(model, &raw mut (*value).model, 1);
            (&raw mut (*value).workspace).write(Workspace::new());
        }
    }
}

/// A model constructor's outcome, as [`initialise_from`] has it written into the storage.
type ModelResult<T> = Result<Model<T, ZEROG_DOF>, ModelError>;

/// Writes `Model::new(joints, gravity)` to `out`. Not inlined, so that the result's stack
/// temporary exists only while it runs, not while the caller builds the
/// joints (the compiler cannot return it straight into the caller's storage: it only does
/// that into memory it knows to be writable, and a C caller's pointer is not).
#[inline(never)]
fn write_model<T: Real>(
    out: &mut MaybeUninit<ModelResult<T>>,
    joints: [Joint<T>; ZEROG_DOF],
    gravity: Vector3<T>,
) {
    out.write(Model::new(joints, gravity));
}

/// Writes the model of the generated kinematics with the parameters at `parameters` and
/// `gravity` to `out` (the model's or a controller's storage). Not inlined, and the joints
/// built in a frame of their own: the joints are the only model-sized value on this frame,
/// and `Model::new`'s result is in `write_model`'s.
///
/// # Safety
/// `parameters` is non-null, aligned and points to `ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF`
/// readable values.
#[inline(never)]
pub(crate) unsafe fn model_into<T: Real>(
    out: &mut MaybeUninit<ModelResult<T>>,
    parameters: *const T,
    gravity: Vector3<T>,
) {
    let mut joints = MaybeUninit::uninit();
    // SAFETY: the caller's contract; `write_joints_with_parameters` writes every joint.
    unsafe {
        write_joints_with_parameters(&mut joints, parameters);
        write_model(out, joints.assume_init(), gravity);
    }
}

impl Opaque for ZerogModelF64 {
    const TAG: u64 = 0x7a65_726f_676d_6438; // "zerogmd8"
    type Value = FfiModel<f64>;
}

impl Opaque for ZerogModelF32 {
    const TAG: u64 = 0x7a65_726f_676d_6434; // "zerogmd4"
    type Value = FfiModel<f32>;
}

unsafe fn init<T: Real, S: Opaque<Value = FfiModel<T>>>(storage: *mut S) -> ZerogStatus {
    // SAFETY: forwarded from the extern fn's contract; `place` gets what `initialise_from`
    // promises, which is `FfiModel::place`'s contract.
    unsafe {
        initialise_from(
            storage,
            |out| {
                let mut joints = MaybeUninit::uninit();
                write_generated_joints(&mut joints);
                write_model(out, joints.assume_init(), generated_gravity());
                Ok(())
            },
            ZerogStatus::from,
            |model, value| FfiModel::place(model, value),
        )
    }
}

unsafe fn init_parameters<T: Real, S: Opaque<Value = FfiModel<T>>>(
    storage: *mut S,
    parameters: *const T,
    gravity: *const T,
) -> ZerogStatus {
    // SAFETY (all blocks): forwarded from the extern fn's contract; `place` as in `init`.
    unsafe {
        initialise_from(
            storage,
            |out| {
                check(parameters)?;
                let gravity = read_vector::<T, 3>(gravity)?;
                model_into(out, parameters, gravity);
                Ok(())
            },
            ZerogStatus::from,
            |model, value| FfiModel::place(model, value),
        )
    }
}

unsafe fn dynamics<T: Real, S: Opaque<Value = FfiModel<T>>>(
    storage: *mut S,
    q: *const T,
    qd: *const T,
    qdd: *const T,
    torque: *mut T,
) -> Result<ZerogStatus, ZerogStatus> {
    // SAFETY (all blocks): forwarded from the extern fn's contract.
    let m = unsafe { value_mut(storage)? };
    let (q, qd, qdd) = unsafe { (read_vector(q)?, read_vector(qd)?, read_vector(qdd)?) };
    check(torque)?;
    let tau = inverse_dynamics(&m.model, &mut m.workspace, &q, &qd, &qdd);
    unsafe { write_vector(torque, &tau) };
    Ok(ZerogStatus::Ok)
}

unsafe fn gravity<T: Real, S: Opaque<Value = FfiModel<T>>>(
    storage: *mut S,
    q: *const T,
    torque: *mut T,
) -> Result<ZerogStatus, ZerogStatus> {
    // SAFETY (all blocks): forwarded from the extern fn's contract.
    let m = unsafe { value_mut(storage)? };
    let q = unsafe { read_vector(q)? };
    check(torque)?;
    let tau = gravity_torque(&m.model, &mut m.workspace, &q);
    unsafe { write_vector(torque, &tau) };
    Ok(ZerogStatus::Ok)
}

/// Initialises `model` with the model generated from the URDF at build time (its masses,
/// inertias, limits and gravity; armature and friction as the URDF gives them, usually zero).
///
/// # Safety
/// `model` is null, or points to a writable `ZerogModelF64` no other call uses meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f64_init(model: *mut ZerogModelF64) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe { init(model) }
}

/// As [`zerog_model_f64_init`], in `f32`.
///
/// # Safety
/// `model` is null, or points to a writable `ZerogModelF32` no other call uses meanwhile.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f32_init(model: *mut ZerogModelF32) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe { init(model) }
}

/// Initialises `model` with the URDF's kinematics and the caller's `parameters`
/// (`ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF` values, link by link:
/// `m, mx, my, mz, Ixx, Ixy, Ixz, Iyy, Iyz, Izz, Ia, fc, fv` with the first moment `m·c` and the
/// inertia about the joint origin; typically identified) and `gravity` (3 values, m/s², base
/// frame; zero for a space robot). `ZEROG_STATUS_INVALID_MODEL` if a value is not finite or a
/// mass, armature or friction is negative. A failed init leaves `model` uninitialised.
///
/// # Safety
/// `model` is null or points to a writable `ZerogModelF64` no other call uses meanwhile;
/// `parameters` and `gravity` are null or point to that many readable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f64_init_parameters(
    model: *mut ZerogModelF64,
    parameters: *const f64,
    gravity: *const f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe { init_parameters(model, parameters, gravity) }
}

/// As [`zerog_model_f64_init_parameters`], in `f32`.
///
/// # Safety
/// As [`zerog_model_f64_init_parameters`], with `ZerogModelF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f32_init_parameters(
    model: *mut ZerogModelF32,
    parameters: *const f32,
    gravity: *const f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe { init_parameters(model, parameters, gravity) }
}

/// Equation (1): `torque = M(q) q̈ + C(q, q̇) q̇ + G(q) + fc sign(q̇) + fv q̇` (armature on the
/// diagonal of M), each array `ZEROG_DOF` values. The values are not checked: NaN in, NaN out.
/// `torque` may alias an input.
///
/// # Safety
/// `model` is null or points to a `ZerogModelF64` (zeroed or initialised) no other call uses
/// meanwhile; each array pointer is null or points to `ZEROG_DOF` values (`torque` writable).
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f64_inverse_dynamics(
    model: *mut ZerogModelF64,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
    torque: *mut f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { dynamics(model, q, qd, qdd, torque) })
}

/// As [`zerog_model_f64_inverse_dynamics`], in `f32`.
///
/// # Safety
/// As [`zerog_model_f64_inverse_dynamics`], with `ZerogModelF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f32_inverse_dynamics(
    model: *mut ZerogModelF32,
    q: *const f32,
    qd: *const f32,
    qdd: *const f32,
    torque: *mut f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { dynamics(model, q, qd, qdd, torque) })
}

/// The gravity torque `G(q)` (`ZEROG_DOF` values each).
///
/// # Safety
/// As [`zerog_model_f64_inverse_dynamics`].
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f64_gravity_torque(
    model: *mut ZerogModelF64,
    q: *const f64,
    torque: *mut f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { gravity(model, q, torque) })
}

/// As [`zerog_model_f64_gravity_torque`], in `f32`.
///
/// # Safety
/// As [`zerog_model_f64_inverse_dynamics`], with `ZerogModelF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_model_f32_gravity_torque(
    model: *mut ZerogModelF32,
    q: *const f32,
    torque: *mut f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { gravity(model, q, torque) })
}
