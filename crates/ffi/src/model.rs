//! The model object of the C ABI: the generated URDF kinematics with the URDF's or the caller's
//! parameters, and a workspace, so C can also evaluate the dynamics directly (equation 1 and
//! the gravity torque) without a controller.

use core::mem::MaybeUninit;

use zerog_dynamics::{Model, Real, Workspace, gravity_torque, inverse_dynamics};

use crate::dimensions::{ZEROG_DOF, ZEROG_PARAMETERS_PER_LINK};
use crate::generated_model::{generated_model, model_with_parameters};
use crate::pointer::{check, read_array, read_vector, write_vector};
use crate::status::{ZerogStatus, status_of};
use crate::storage::{Opaque, ZerogModelF32, ZerogModelF64, initialise, value_mut};

const PARAMETER_COUNT: usize = ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF;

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

    /// Writes `model` and a fresh workspace into `place`, field by field (no temporary of
    /// the whole object on the stack).
    fn write(place: &mut MaybeUninit<Self>, model: Model<T, N>) {
        let p = place.as_mut_ptr();
        // SAFETY: `p` is valid for writes; the fields are written without reading them.
        unsafe {
            (&raw mut (*p).model).write(model);
            (&raw mut (*p).workspace).write(Workspace::new());
        }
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
    // SAFETY: forwarded from the extern fn's contract.
    unsafe {
        initialise(storage, |place| {
            FfiModel::write(place, generated_model()?);
            Ok(())
        })
    }
}

unsafe fn init_parameters<T: Real, S: Opaque<Value = FfiModel<T>>>(
    storage: *mut S,
    parameters: *const T,
    gravity: *const T,
) -> ZerogStatus {
    // SAFETY: forwarded from the extern fn's contract.
    unsafe {
        initialise(storage, |place| {
            let parameters = read_array::<T, PARAMETER_COUNT>(parameters)?;
            let gravity = read_array::<T, 3>(gravity)?;
            FfiModel::write(place, model_with_parameters(&parameters, &gravity)?);
            Ok(())
        })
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
