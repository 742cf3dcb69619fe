//! Cascaded PD+ through the C ABI (eq. 36): an outer position loop makes a velocity reference,
//! an inner velocity loop with a filtered derivative makes the torque, on top of the dynamic
//! feedforward.

use zerog_controllers::{CascadeGains, CascadeLaw, VelocityFeedforward};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{self, FfiController};
use crate::dimensions::ZEROG_DOF;
use crate::reference::ZerogReference;
use crate::safety::ZerogSafety;
use crate::status::{ZerogStatus, ZerogStepReport, status_of};
use crate::storage::{Opaque, ZerogCascadeF32, ZerogCascadeF64, ZerogModelF32, ZerogModelF64};

/// The values of [`ZerogCascadeGains::velocity_feedforward`].
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogVelocityFeedforward {
    /// `v_ref = q̇_d + K_p e + K_d ė`: no velocity-proportional lag (the default).
    Desired = 0,
    /// `v_ref = K_p e + K_d ė`, eq. (36) as printed.
    Off = 1,
}

/// Cascaded PD+ gains.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogCascadeGains<T> {
    /// Outer `K_p` [1/s], finite, `>= 0`.
    pub position_kp: [T; ZEROG_DOF],
    /// Outer `K_d` (on ė), finite, `>= 0`.
    pub position_kd: [T; ZEROG_DOF],
    /// Inner `K_P*` [N m s/rad], finite, `>= 0`.
    pub velocity_kp: [T; ZEROG_DOF],
    /// Inner `K_D*` [N m s²/rad], finite, `>= 0`.
    pub velocity_kd: [T; ZEROG_DOF],
    /// Time constant of the inner derivative's filter, in seconds, finite, `>= 0`.
    pub derivative_filter_time: T,
    /// One of `ZEROG_VELOCITY_FEEDFORWARD_*`.
    pub velocity_feedforward: u32,
}

/// The law for `gains` (checked).
pub fn cascade_law<T: Real>(
    gains: &ZerogCascadeGains<T>,
) -> Result<CascadeLaw<T, ZEROG_DOF>, ZerogStatus> {
    let velocity_feedforward = match gains.velocity_feedforward {
        v if v == ZerogVelocityFeedforward::Desired as u32 => VelocityFeedforward::Desired,
        v if v == ZerogVelocityFeedforward::Off as u32 => VelocityFeedforward::Off,
        _ => return Err(ZerogStatus::UnknownEnumValue),
    };
    Ok(CascadeLaw::new(&CascadeGains {
        position_kp: SVector::from(gains.position_kp),
        position_kd: SVector::from(gains.position_kd),
        velocity_kp: SVector::from(gains.velocity_kp),
        velocity_kd: SVector::from(gains.velocity_kd),
        derivative_filter_time: gains.derivative_filter_time,
        velocity_feedforward,
    })?)
}

impl Opaque for ZerogCascadeF64 {
    const TAG: u64 = 0x7a65726f67637308;
    type Value = FfiController<f64, CascadeLaw<f64, ZEROG_DOF>>;
}

impl Opaque for ZerogCascadeF32 {
    const TAG: u64 = 0x7a65726f67637304;
    type Value = FfiController<f32, CascadeLaw<f32, ZEROG_DOF>>;
}

/// Initialises `controller` as a cascaded PD+ controller: a copy of `model` (which may be
/// discarded afterwards) in `gravity_mode` (`ZEROG_GRAVITY_MODE_GROUND`: gravity compensation,
/// eq. 20; `ZEROG_GRAVITY_MODE_SPACE`: gravity term removed, eq. 37), tracking `reference` from
/// time 0 with `gains`, behind the limits of `safety`. `ZEROG_STATUS_INVALID_CONFIG` or
/// `ZEROG_STATUS_UNKNOWN_ENUM_VALUE` name a bad field; a failed init leaves `controller`
/// uninitialised.
///
/// # Safety
/// `controller` is null or points to a `ZerogCascadeF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_init(
    controller: *mut ZerogCascadeF64,
    model: *const ZerogModelF64,
    gravity_mode: u32,
    reference: *const ZerogReference<f64>,
    gains: *const ZerogCascadeGains<f64>,
    safety: *const ZerogSafety<f64>,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe {
        controller::init(
            controller,
            model,
            gravity_mode,
            reference,
            gains,
            safety,
            cascade_law,
        )
    }
}

/// As [`zerog_cascade_f64_init`], without a model object: the controller's model is the generated
/// kinematics with `parameters` (`ZEROG_PARAMETERS_PER_LINK` per link, in the order of
/// [`zerog_model_f64_init_parameters`]) and `gravity` (3 values, in the base frame), built inside
/// `controller`'s own storage, which the controller then overwrites with its copy of it. The same
/// controller as `zerog_model_f64_init_parameters` followed by `zerog_cascade_f64_init`, for a
/// firmware that needs the model only to make the controller: it needs no `ZerogModelF64` storage,
/// and so not its RAM. A model error is reported as `zerog_model_f64_init_parameters` reports it.
///
/// # Safety
/// As [`zerog_cascade_f64_init`]; `parameters` and `gravity` are null or point to that many
/// readable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_init_parameters(
    controller: *mut ZerogCascadeF64,
    parameters: *const f64,
    gravity: *const f64,
    gravity_mode: u32,
    reference: *const ZerogReference<f64>,
    gains: *const ZerogCascadeGains<f64>,
    safety: *const ZerogSafety<f64>,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe {
        controller::init_parameters(
            controller,
            parameters,
            gravity,
            gravity_mode,
            reference,
            gains,
            safety,
            cascade_law,
        )
    }
}

/// One servo step. `period` (seconds) is the measured time since the previous step, `q` and
/// `qd` the measured joint positions and velocities. Writes `ZEROG_DOF` torques to `torque`
/// (which may alias an input) and, if `report` is not null, the report. Returns `OK` or
/// `LIMITED` with the law's (clipped) torque, a `FAULT_*` status with the fault torque (the
/// fault latches until reset), or a refusal (`>= 16`) having written nothing. Never panics;
/// the same instruction count for every finite input.
///
/// # Safety
/// `controller` is null or points to a `ZerogCascadeF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_step(
    controller: *mut ZerogCascadeF64,
    period: f64,
    q: *const f64,
    qd: *const f64,
    torque: *mut f64,
    report: *mut ZerogStepReport,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::step(controller, period, q, qd, torque, report) })
}

/// Clears a latched fault, the law's filter state and the rate limiter's memory (the next
/// torque is not rate-limited). The clock keeps its time: the next step samples the reference
/// there again.
///
/// # Safety
/// `controller` is null or points to a `ZerogCascadeF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_reset(controller: *mut ZerogCascadeF64) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::reset(controller) })
}

/// Moves the controller's clock: the next step samples the reference at `time` (seconds)
/// (finite, else `ZEROG_STATUS_INVALID_CONFIG`).
///
/// # Safety
/// `controller` is null or points to a `ZerogCascadeF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_set_time(
    controller: *mut ZerogCascadeF64,
    time: f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_time(controller, time) })
}

/// For a `ZEROG_REFERENCE_KIND_EXTERNAL` reference: the desired position, velocity and
/// acceleration the next steps track (`ZEROG_DOF` finite values each, else
/// `ZEROG_STATUS_INVALID_CONFIG`); `ZEROG_STATUS_NOT_EXTERNAL_REFERENCE` for another kind.
///
/// # Safety
/// `controller` is null or points to a `ZerogCascadeF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f64_set_desired(
    controller: *mut ZerogCascadeF64,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_desired(controller, q, qd, qdd) })
}

/// As [`zerog_cascade_f64_init`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_init`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_init(
    controller: *mut ZerogCascadeF32,
    model: *const ZerogModelF32,
    gravity_mode: u32,
    reference: *const ZerogReference<f32>,
    gains: *const ZerogCascadeGains<f32>,
    safety: *const ZerogSafety<f32>,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe {
        controller::init(
            controller,
            model,
            gravity_mode,
            reference,
            gains,
            safety,
            cascade_law,
        )
    }
}

/// As [`zerog_cascade_f64_init_parameters`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_init_parameters`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_init_parameters(
    controller: *mut ZerogCascadeF32,
    parameters: *const f32,
    gravity: *const f32,
    gravity_mode: u32,
    reference: *const ZerogReference<f32>,
    gains: *const ZerogCascadeGains<f32>,
    safety: *const ZerogSafety<f32>,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    unsafe {
        controller::init_parameters(
            controller,
            parameters,
            gravity,
            gravity_mode,
            reference,
            gains,
            safety,
            cascade_law,
        )
    }
}

/// As [`zerog_cascade_f64_step`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_step`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_step(
    controller: *mut ZerogCascadeF32,
    period: f32,
    q: *const f32,
    qd: *const f32,
    torque: *mut f32,
    report: *mut ZerogStepReport,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::step(controller, period, q, qd, torque, report) })
}

/// As [`zerog_cascade_f64_reset`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_reset`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_reset(controller: *mut ZerogCascadeF32) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::reset(controller) })
}

/// As [`zerog_cascade_f64_set_time`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_set_time`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_set_time(
    controller: *mut ZerogCascadeF32,
    time: f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_time(controller, time) })
}

/// As [`zerog_cascade_f64_set_desired`], in `f32`.
///
/// # Safety
/// As [`zerog_cascade_f64_set_desired`], with `ZerogCascadeF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_cascade_f32_set_desired(
    controller: *mut ZerogCascadeF32,
    q: *const f32,
    qd: *const f32,
    qdd: *const f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_desired(controller, q, qd, qdd) })
}
