//! What the controllers of the C ABI share: construction from the C descriptions, the checked
//! step, reset, clock and external-reference calls, which each law's generated `extern "C"`
//! functions call (see `crate::law`).

use core::mem::MaybeUninit;

use zerog_controllers::{ControlLaw, Controller, GravityMode, ReferenceSample};
use zerog_dynamics::{Model, ModelError, Real};

use crate::dimensions::ZEROG_DOF;
use crate::model::{FfiModel, model_into};
use crate::pointer::{check, read_config, read_vector, write_vector};
use crate::reference::{AnyReference, ZerogReference};
use crate::safety::ZerogSafety;
use crate::status::{ZerogStatus, ZerogStepReport};
use crate::storage::{MEASURING, Opaque, ResultSlot, Slot, stale_sizes, value, value_mut};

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
    let slot = match start(storage) {
        Ok(slot) => slot,
        Err(status) => return status,
    };
    // SAFETY (all blocks): forwarded from the caller's contract; the model storage is not the
    // controller's.
    let model = match unsafe { value(model) } {
        Ok(m) => &raw const m.model,
        Err(status) => return status,
    };
    finish(slot, S::TAG, unsafe {
        build(slot, model, mode, reference, gains, safety, law)
    })
}

/// As [`init`], on the generated kinematics with the `ZEROG_PARAMETERS_PER_LINK * ZEROG_DOF`
/// `parameters` and `gravity`, without a model object: the model is built inside the
/// controller's own storage (before the controller, which copies it, overwrites it), so a
/// firmware needs no `ZerogModel*` storage (and so not its RAM) for its init.
///
/// # Safety
/// As [`init`]; `parameters` and `gravity` null or pointing to that many readable values.
// The seven arguments of the C entry points, and the law's constructor.
#[allow(clippy::too_many_arguments)]
pub(crate) unsafe fn init_parameters<T, L, S, G>(
    storage: *mut S,
    parameters: *const T,
    gravity: *const T,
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
{
    const {
        assert!(
            MEASURING || size_of::<ResultSlot<Model<T, ZEROG_DOF>, ModelError>>() <= size_of::<S>(),
            stale_sizes!()
        );
        assert!(align_of::<ResultSlot<Model<T, ZEROG_DOF>, ModelError>>() <= align_of::<S>());
    }
    let slot = match start(storage) {
        Ok(slot) => slot,
        Err(status) => return status,
    };
    let building = storage.cast::<ResultSlot<Model<T, ZEROG_DOF>, ModelError>>();
    // SAFETY (all blocks): forwarded from the caller's contract; the storage holds a
    // `ResultSlot` of the model (asserted above), no reference into it is alive, and the
    // caller's arrays are checked before they are read.
    let built = (|| {
        check(parameters)?;
        let gravity = unsafe { read_vector::<T, 3>(gravity)? };
        unsafe { model_into(&mut (*building).result, parameters, gravity) };
        Ok(())
    })();
    if let Err(status) = built {
        return finish(slot, S::TAG, Err(status));
    }
    // `model_into` wrote the result. The model stays where it is, in the storage: `build`
    // reads it (Controller::new copies it) before anything writes the controller there.
    let model = match unsafe { (*building).result.assume_init_ref() } {
        Ok(m) => m as *const Model<T, ZEROG_DOF>,
        Err(e) => return finish(slot, S::TAG, Err((*e).into())),
    };
    finish(slot, S::TAG, unsafe {
        build(slot, model, mode, reference, gains, safety, law)
    })
}

/// Checks `storage` and clears its tag (so storage whose `_init` fails is refused
/// afterwards rather than left holding the old object).
fn start<S: Opaque>(storage: *mut S) -> Result<*mut Slot<S::Value>, ZerogStatus> {
    const {
        assert!(
            MEASURING || size_of::<Slot<S::Value>>() <= size_of::<S>(),
            stale_sizes!()
        );
        assert!(align_of::<Slot<S::Value>>() <= align_of::<S>());
    }
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: checked non-null and aligned; large enough (asserted above); the caller of
    // the `_init` guarantees exclusive access. A raw write: the old contents may be anything.
    unsafe { (&raw mut (*slot).tag).write(0) };
    Ok(slot)
}

/// Sets `slot`'s tag to `tag` once `built` says its value is complete; the init's status.
fn finish<V>(slot: *mut Slot<V>, tag: u64, built: Result<(), ZerogStatus>) -> ZerogStatus {
    match built {
        Ok(()) => {
            // SAFETY: `slot` came from `start` (checked storage of the init's caller).
            unsafe { (&raw mut (*slot).tag).write(tag) };
            ZerogStatus::Ok
        }
        Err(status) => status,
    }
}

/// Checks the descriptions and builds the controller on `model` into `slot`'s value. The
/// model is a raw pointer, not a `&Model` argument: in `init_parameters` it lies inside the
/// slot, and a reference argument would be assumed unaliased for the whole call, including
/// the final write; the reference made here lives only while `Controller::new` runs.
///
/// # Safety
/// `slot` from [`start`]; `model` points to a complete model that nothing writes until
/// `Controller::new` returned; the other pointers as in [`init`].
// Not inlined: in `init_parameters`, its frame (the controller's parts) and `model_into`'s (the
// model's) are then on the stack one after the other, not one on top of the other.
#[inline(never)]
unsafe fn build<T, L, G>(
    slot: *mut Slot<FfiController<T, L>>,
    model: *const Model<T, ZEROG_DOF>,
    mode: u32,
    reference: *const ZerogReference<T>,
    gains: *const G,
    safety: *const ZerogSafety<T>,
    law: impl FnOnce(&G) -> Result<L, ZerogStatus>,
) -> Result<(), ZerogStatus>
where
    T: Real,
    L: ControlLaw<T, ZEROG_DOF>,
{
    let mode = gravity_mode(mode)?;
    // SAFETY (all blocks): the caller's contract.
    let reference = AnyReference::new(unsafe { read_config(reference)? })?;
    let law = law(unsafe { read_config(gains)? })?;
    let safety = unsafe { read_config(safety)? }.config()?;
    // A match, not `?`: `?` moves the kilobytes of controller once more on the stack.
    match Controller::new(unsafe { &*model }, mode, reference, law, &safety) {
        Ok(controller) => {
            unsafe { (&raw mut (*slot).value).write(MaybeUninit::new(controller)) };
            Ok(())
        }
        Err(e) => Err(e.into()),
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
