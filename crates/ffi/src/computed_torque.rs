//! Computed torque through the C ABI, for comparison: the estimated model inverted at the
//! measured state, `M̂(q)(q̈_d + K_D ė + K_P e) + Ĉ q̇ + Ĝ + friction`, one RNEA per step.

use zerog_controllers::{ComputedTorqueGains, ComputedTorqueLaw};
use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::controller::{self, FfiController};
use crate::dimensions::ZEROG_DOF;
use crate::reference::ZerogReference;
use crate::safety::ZerogSafety;
use crate::status::{ZerogStatus, ZerogStepReport, status_of};
use crate::storage::{
    Opaque, ZerogComputedTorqueF32, ZerogComputedTorqueF64, ZerogModelF32, ZerogModelF64,
};

/// Computed-torque gains, in acceleration units.
#[repr(C)]
#[derive(Clone, Copy, Debug)]
pub struct ZerogComputedTorqueGains<T> {
    /// `K_P` [1/s²], finite, `>= 0`.
    pub kp: [T; ZEROG_DOF],
    /// `K_D` [1/s], finite, `>= 0`.
    pub kd: [T; ZEROG_DOF],
}

/// The law for `gains` (checked).
pub fn computed_torque_law<T: Real>(
    gains: &ZerogComputedTorqueGains<T>,
) -> Result<ComputedTorqueLaw<T, ZEROG_DOF>, ZerogStatus> {
    Ok(ComputedTorqueLaw::new(ComputedTorqueGains {
        kp: SVector::from(gains.kp),
        kd: SVector::from(gains.kd),
    })?)
}

impl Opaque for ZerogComputedTorqueF64 {
    const TAG: u64 = 0x7a65726f67637408;
    type Value = FfiController<f64, ComputedTorqueLaw<f64, ZEROG_DOF>>;
}

impl Opaque for ZerogComputedTorqueF32 {
    const TAG: u64 = 0x7a65726f67637404;
    type Value = FfiController<f32, ComputedTorqueLaw<f32, ZEROG_DOF>>;
}

/// Initialises `controller` as a computed-torque controller: a copy of `model` (which may be
/// discarded afterwards) in `gravity_mode` (`ZEROG_GRAVITY_MODE_GROUND`: gravity compensation,
/// eq. 20; `ZEROG_GRAVITY_MODE_SPACE`: gravity term removed, eq. 37), tracking `reference` from
/// time 0 with `gains`, behind the limits of `safety`. `ZEROG_STATUS_INVALID_CONFIG` or
/// `ZEROG_STATUS_UNKNOWN_ENUM_VALUE` name a bad field; a failed init leaves `controller`
/// uninitialised.
///
/// # Safety
/// `controller` is null or points to a `ZerogComputedTorqueF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_init(
    controller: *mut ZerogComputedTorqueF64,
    model: *const ZerogModelF64,
    gravity_mode: u32,
    reference: *const ZerogReference<f64>,
    gains: *const ZerogComputedTorqueGains<f64>,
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
            computed_torque_law,
        )
    }
}

/// As [`zerog_computed_torque_f64_init`], without a model object: the controller's model is the
/// generated kinematics with `parameters` (`ZEROG_PARAMETERS_PER_LINK` per link, in the order of
/// [`zerog_model_f64_init_parameters`]) and `gravity` (3 values, in the base frame), built inside
/// `controller`'s own storage, which the controller then overwrites with its copy of it. The same
/// controller as `zerog_model_f64_init_parameters` followed by `zerog_computed_torque_f64_init`,
/// for a firmware that needs the model only to make the controller: it needs no `ZerogModelF64`
/// storage, and so not its RAM. A model error is reported as `zerog_model_f64_init_parameters`
/// reports it.
///
/// # Safety
/// As [`zerog_computed_torque_f64_init`]; `parameters` and `gravity` are null or point to that many
/// readable values.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_init_parameters(
    controller: *mut ZerogComputedTorqueF64,
    parameters: *const f64,
    gravity: *const f64,
    gravity_mode: u32,
    reference: *const ZerogReference<f64>,
    gains: *const ZerogComputedTorqueGains<f64>,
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
            computed_torque_law,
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
/// `controller` is null or points to a `ZerogComputedTorqueF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_step(
    controller: *mut ZerogComputedTorqueF64,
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
/// `controller` is null or points to a `ZerogComputedTorqueF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_reset(
    controller: *mut ZerogComputedTorqueF64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::reset(controller) })
}

/// Moves the controller's clock: the next step samples the reference at `time` (seconds)
/// (finite, else `ZEROG_STATUS_INVALID_CONFIG`).
///
/// # Safety
/// `controller` is null or points to a `ZerogComputedTorqueF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_set_time(
    controller: *mut ZerogComputedTorqueF64,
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
/// `controller` is null or points to a `ZerogComputedTorqueF64` that is zeroed or was passed to an `_init`, and
/// no other call uses it meanwhile; every other pointer is null or points to memory of its
/// documented size (`ZEROG_DOF` values for an array), writable for an output.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f64_set_desired(
    controller: *mut ZerogComputedTorqueF64,
    q: *const f64,
    qd: *const f64,
    qdd: *const f64,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_desired(controller, q, qd, qdd) })
}

/// As [`zerog_computed_torque_f64_init`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_init`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_init(
    controller: *mut ZerogComputedTorqueF32,
    model: *const ZerogModelF32,
    gravity_mode: u32,
    reference: *const ZerogReference<f32>,
    gains: *const ZerogComputedTorqueGains<f32>,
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
            computed_torque_law,
        )
    }
}

/// As [`zerog_computed_torque_f64_init_parameters`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_init_parameters`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_init_parameters(
    controller: *mut ZerogComputedTorqueF32,
    parameters: *const f32,
    gravity: *const f32,
    gravity_mode: u32,
    reference: *const ZerogReference<f32>,
    gains: *const ZerogComputedTorqueGains<f32>,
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
            computed_torque_law,
        )
    }
}

/// As [`zerog_computed_torque_f64_step`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_step`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_step(
    controller: *mut ZerogComputedTorqueF32,
    period: f32,
    q: *const f32,
    qd: *const f32,
    torque: *mut f32,
    report: *mut ZerogStepReport,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::step(controller, period, q, qd, torque, report) })
}

/// As [`zerog_computed_torque_f64_reset`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_reset`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_reset(
    controller: *mut ZerogComputedTorqueF32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::reset(controller) })
}

/// As [`zerog_computed_torque_f64_set_time`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_set_time`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_set_time(
    controller: *mut ZerogComputedTorqueF32,
    time: f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_time(controller, time) })
}

/// As [`zerog_computed_torque_f64_set_desired`], in `f32`.
///
/// # Safety
/// As [`zerog_computed_torque_f64_set_desired`], with `ZerogComputedTorqueF32` and `float`.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn zerog_computed_torque_f32_set_desired(
    controller: *mut ZerogComputedTorqueF32,
    q: *const f32,
    qd: *const f32,
    qdd: *const f32,
) -> ZerogStatus {
    // SAFETY: the caller's contract.
    status_of(unsafe { controller::set_desired(controller, q, qd, qdd) })
}
