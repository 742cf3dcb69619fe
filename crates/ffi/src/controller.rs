//! What the four controller kinds of the C ABI share: construction from the C descriptions,
//! the checked step, reset, clock and external-reference calls. Each kind's file adds its gains
//! and its `extern "C"` functions.

use zerog_controllers::{ControlLaw, Controller, GravityMode, ReferenceSample};
use zerog_dynamics::Real;

use crate::dimensions::ZEROG_DOF;
use crate::model::FfiModel;
use crate::pointer::{check, read_config, read_vector, write_vector};
use crate::reference::{AnyReference, ZerogReference};
use crate::safety::ZerogSafety;
use crate::status::{ZerogStatus, ZerogStepReport};
use crate::storage::{Opaque, initialise, value, value_mut};

/// A controller of the C ABI: law `L` on the reference chosen at init.
pub type FfiController<T, L, const N: usize = ZEROG_DOF> = Controller<T, N, AnyReference<T, N>, L>;

/// The values of a controller's `gravity_mode` argument.
#[repr(u32)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum ZerogGravityMode {
    /// Gravity compensation (eq. 20): on the ground, standing in for microgravity.
    Ground = 0,
    /// Gravity term removed (eq. 37): the controller a space robot flies.
    Space = 1,
}

/// The controllers' gravity mode for a `ZEROG_GRAVITY_MODE_*` value.
pub fn gravity_mode(value: u32) -> Result<GravityMode, ZerogStatus> {
    match value {
        v if v == ZerogGravityMode::Ground as u32 => Ok(GravityMode::Ground),
        v if v == ZerogGravityMode::Space as u32 => Ok(GravityMode::Space),
        _ => Err(ZerogStatus::UnknownEnumValue),
    }
}

/// Builds a controller into `storage` from the C descriptions; `law` checks the gains.
///
/// # Safety
/// Each pointer is null, or aligned and valid for its type (`storage` writable and used by no
/// other call meanwhile).
pub(crate) unsafe fn init<T, L, S, M, G>(
    storage: *mut S,
    model: *const M,
    mode: u32,
    reference: *const ZerogReference<T>,
    gains: *const G,
    safety: *const ZerogSafety<T>,
    law: impl FnOnce(&G) -> Result<L, ZerogStatus>,
) -> ZerogStatus
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
    S: Opaque<Value = FfiController<T, L>>,
    M: Opaque<Value = FfiModel<T>>,
{
    // SAFETY (all blocks): forwarded from the caller's contract.
    unsafe {
        initialise(storage, |place| {
            let model = &value(model)?.model;
            let mode = gravity_mode(mode)?;
            let reference = AnyReference::new(read_config(reference)?)?;
            let law = law(read_config(gains)?)?;
            let safety = read_config(safety)?.config()?;
            // A match, not `?`: `?` moves the kilobytes of controller once more on the stack.
            match Controller::new(model, mode, reference, law, &safety) {
                Ok(controller) => {
                    place.write(controller);
                    Ok(())
                }
                Err(e) => Err(e.into()),
            }
        })
    }
}

/// One checked step: every pointer is checked before anything is computed or written.
///
/// # Safety
/// Each pointer is null, or aligned and valid for its documented size (`storage` zeroed or
/// initialised and used by no other call meanwhile; `torque` and `report` writable).
pub(crate) unsafe fn step<T, L, S>(
    storage: *mut S,
    period: T,
    q: *const T,
    qd: *const T,
    torque: *mut T,
    report: *mut ZerogStepReport,
) -> Result<ZerogStatus, ZerogStatus>
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
    S: Opaque<Value = FfiController<T, L>>,
{
    // SAFETY (all blocks): forwarded from the caller's contract; pointers checked first.
    let controller = unsafe { value_mut(storage)? };
    let (q, qd) = unsafe { (read_vector(q)?, read_vector(qd)?) };
    check(torque)?;
    if !report.is_null() {
        check(report)?;
    }
    let command = controller.step(period, &q, &qd);
    unsafe { write_vector(torque, &command.torque) };
    if !report.is_null() {
        unsafe { report.write(ZerogStepReport::of_step(&command.status)) };
    }
    Ok(ZerogStatus::of_step(&command.status))
}

/// Clears a latched fault and the law's and rate limiter's memory.
///
/// # Safety
/// As [`step`] for `storage`.
pub(crate) unsafe fn reset<T, L, S>(storage: *mut S) -> Result<ZerogStatus, ZerogStatus>
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
    S: Opaque<Value = FfiController<T, L>>,
{
    // SAFETY: forwarded from the caller's contract.
    unsafe { value_mut(storage)? }.reset();
    Ok(ZerogStatus::Ok)
}

/// Moves the clock to `time`.
///
/// # Safety
/// As [`step`] for `storage`.
pub(crate) unsafe fn set_time<T, L, S>(storage: *mut S, time: T) -> Result<ZerogStatus, ZerogStatus>
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
    S: Opaque<Value = FfiController<T, L>>,
{
    // SAFETY: forwarded from the caller's contract.
    unsafe { value_mut(storage)? }.set_time(time)?;
    Ok(ZerogStatus::Ok)
}

/// Feeds an external reference.
///
/// # Safety
/// As [`step`] for `storage`; `q`, `qd`, `qdd` null or `ZEROG_DOF` readable values each.
pub(crate) unsafe fn set_desired<T, L, S>(
    storage: *mut S,
    q: *const T,
    qd: *const T,
    qdd: *const T,
) -> Result<ZerogStatus, ZerogStatus>
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
    S: Opaque<Value = FfiController<T, L>>,
{
    // SAFETY (all blocks): forwarded from the caller's contract.
    let controller = unsafe { value_mut(storage)? };
    let sample = unsafe {
        ReferenceSample {
            q: read_vector(q)?,
            qd: read_vector(qd)?,
            qdd: read_vector(qdd)?,
        }
    };
    controller.reference().set_desired(sample)?;
    Ok(ZerogStatus::Ok)
}
