//! Caller-owned storage for the library's objects. C declares an object of one of the opaque
//! types below (a `static`, or a local), whose size the header gives as a constant, and passes
//! its address; the library writes a tagged value into it. Nothing is allocated, and a step on
//! storage that no `_init` filled (a zeroed `static`, say) is refused by the tag check.
//!
//! The word counts are `a + b · ZEROG_DOF`: fitted to the objects' sizes at 1 to 12 joints,
//! plus 8 words and 2 words per joint of slack so that a field added to a controller does not
//! break the build at once (a test checks the fit and the slack; a compile-time assertion
//! catches an object that outgrew its storage).

use core::mem::MaybeUninit;

use crate::dimensions::ZEROG_DOF;
use crate::pointer::check;
use crate::status::ZerogStatus;

/// 64-bit words of a [`ZerogModelF64`].
pub const ZEROG_MODEL_F64_WORDS: usize = 15 + 74 * ZEROG_DOF;
/// 64-bit words of a [`ZerogModelF32`].
pub const ZEROG_MODEL_F32_WORDS: usize = 14 + 38 * ZEROG_DOF;
/// 64-bit words of a [`ZerogPdPlusF64`].
pub const ZEROG_PD_PLUS_F64_WORDS: usize = 34 + 95 * ZEROG_DOF;
/// 64-bit words of a [`ZerogPdPlusF32`].
pub const ZEROG_PD_PLUS_F32_WORDS: usize = 21 + 49 * ZEROG_DOF;
/// 64-bit words of a [`ZerogVsF64`].
pub const ZEROG_VS_F64_WORDS: usize = 34 + 97 * ZEROG_DOF;
/// 64-bit words of a [`ZerogVsF32`].
pub const ZEROG_VS_F32_WORDS: usize = 21 + 50 * ZEROG_DOF;
/// 64-bit words of a [`ZerogCascadeF64`].
pub const ZEROG_CASCADE_F64_WORDS: usize = 37 + 99 * ZEROG_DOF;
/// 64-bit words of a [`ZerogCascadeF32`].
pub const ZEROG_CASCADE_F32_WORDS: usize = 23 + 51 * ZEROG_DOF;
/// 64-bit words of a [`ZerogComputedTorqueF64`].
pub const ZEROG_COMPUTED_TORQUE_F64_WORDS: usize = 34 + 95 * ZEROG_DOF;
/// 64-bit words of a [`ZerogComputedTorqueF32`].
pub const ZEROG_COMPUTED_TORQUE_F32_WORDS: usize = 21 + 49 * ZEROG_DOF;

/// A model (URDF kinematics, parameters, gravity) and its scratch workspace, in `f64`.
#[repr(C)]
pub struct ZerogModelF64 {
    _opaque: [u64; ZEROG_MODEL_F64_WORDS],
}

/// A model and its scratch workspace, in `f32`.
#[repr(C)]
pub struct ZerogModelF32 {
    _opaque: [u64; ZEROG_MODEL_F32_WORDS],
}

/// A PD+ controller, in `f64`.
#[repr(C)]
pub struct ZerogPdPlusF64 {
    _opaque: [u64; ZEROG_PD_PLUS_F64_WORDS],
}

/// A PD+ controller, in `f32`.
#[repr(C)]
pub struct ZerogPdPlusF32 {
    _opaque: [u64; ZEROG_PD_PLUS_F32_WORDS],
}

/// A variable-structure controller, in `f64`.
#[repr(C)]
pub struct ZerogVsF64 {
    _opaque: [u64; ZEROG_VS_F64_WORDS],
}

/// A variable-structure controller, in `f32`.
#[repr(C)]
pub struct ZerogVsF32 {
    _opaque: [u64; ZEROG_VS_F32_WORDS],
}

/// A cascaded PD+ controller, in `f64`.
#[repr(C)]
pub struct ZerogCascadeF64 {
    _opaque: [u64; ZEROG_CASCADE_F64_WORDS],
}

/// A cascaded PD+ controller, in `f32`.
#[repr(C)]
pub struct ZerogCascadeF32 {
    _opaque: [u64; ZEROG_CASCADE_F32_WORDS],
}

/// A computed-torque controller, in `f64`.
#[repr(C)]
pub struct ZerogComputedTorqueF64 {
    _opaque: [u64; ZEROG_COMPUTED_TORQUE_F64_WORDS],
}

/// A computed-torque controller, in `f32`.
#[repr(C)]
pub struct ZerogComputedTorqueF32 {
    _opaque: [u64; ZEROG_COMPUTED_TORQUE_F32_WORDS],
}

/// An opaque storage type and the value it holds.
pub(crate) trait Opaque {
    /// Written after the value, cleared before it is replaced: distinct per type, so storage
    /// of one type passed (through a cast) as another is refused too.
    const TAG: u64;
    /// What the storage holds.
    type Value;
}

/// The layout inside the storage: the tag, then the value.
#[repr(C)]
#[doc(hidden)]
pub struct Slot<V> {
    /// `Opaque::TAG` once initialised.
    pub tag: u64,
    /// The object, valid while the tag is set.
    pub value: MaybeUninit<V>,
}

/// The layout inside the storage while [`initialise_from`] (or a controller's init without a
/// model object) runs: the tag, then a constructor's `Result`, over the bytes that hold the
/// value afterwards.
#[repr(C)]
pub(crate) struct ResultSlot<V, E> {
    pub(crate) tag: u64,
    pub(crate) result: MaybeUninit<Result<V, E>>,
}

/// Builds a value into `storage` from a constructor that returns it (or its first part) in a
/// `Result`, as the model's constructor does: `build` writes the constructor's `Result` into
/// the storage itself, through the `&mut` it is given, and returns `Ok(())` (or refuses,
/// having written nothing); on `Ok`, `place` moves the part from there to the slot's value (a
/// `memmove` within the storage, onto itself when the `Result` keeps its payload at offset 0)
/// and writes the value's other fields. Why: matching a
/// returned `Result` and moving its `Ok` value into the storage costs a second copy of the
/// value on the stack; written whole into the storage and matched there, the `Result` is
/// copied once, from the stack temporary the constructor returned it into. (That temporary
/// remains: the compiler returns a value straight into memory only when it knows the memory
/// to be writable, a stack slot or a return slot, never through a C caller's pointer; a
/// `build` that is not inlined keeps it out of the caller's frame.) The tag is cleared first,
/// so storage whose `_init` failed is refused afterwards rather than left holding the old
/// object.
///
/// # Safety
/// If `storage` is non-null and aligned, it must point to a writable `S` that no other call
/// uses meanwhile. `build` must have written its `&mut` when it returns `Ok`. `place`, given a
/// complete part and the slot's value (valid for writes, possibly overlapping the part), must
/// move the part there (reading it before anything overwrites it) and complete the value.
pub(crate) unsafe fn initialise_from<S: Opaque, P, E: Copy>(
    storage: *mut S,
    build: impl FnOnce(&mut MaybeUninit<Result<P, E>>) -> Result<(), ZerogStatus>,
    error: impl FnOnce(E) -> ZerogStatus,
    place: impl FnOnce(*const P, *mut S::Value),
) -> ZerogStatus {
    const {
        assert!(size_of::<Slot<S::Value>>() <= size_of::<S>());
        assert!(align_of::<Slot<S::Value>>() <= align_of::<S>());
        assert!(size_of::<ResultSlot<P, E>>() <= size_of::<S>());
        assert!(align_of::<ResultSlot<P, E>>() <= align_of::<S>());
    }
    if let Err(status) = check(storage) {
        return status;
    }
    let building = storage.cast::<ResultSlot<P, E>>();
    // SAFETY: checked non-null and aligned; the storage is large enough for either layout
    // (asserted above) and the caller guarantees exclusive access. Raw writes and a
    // MaybeUninit: the old contents may be anything.
    unsafe { (&raw mut (*building).tag).write(0) };
    if let Err(status) = build(unsafe { &mut (*building).result }) {
        return status;
    }
    // SAFETY: `build` returned `Ok`, so it wrote the `Result` (the caller's contract).
    let part: *const P = match unsafe { (*building).result.assume_init_ref() } {
        Ok(part) => part,
        Err(e) => return error(*e),
    };
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: `part` is complete (`build` returned it as `Ok`) and the slot's value is valid
    // for writes (as above); `place` moves the part, so the `Result` it came from is dead
    // storage afterwards, and completes the value, so the tag may be set.
    place(part, unsafe { (&raw mut (*slot).value).cast::<S::Value>() });
    unsafe { (&raw mut (*slot).tag).write(S::TAG) };
    ZerogStatus::Ok
}

/// The value in initialised `storage`, for exclusive use.
///
/// # Safety
/// If `storage` is non-null and aligned, it must point to an `S` that is zeroed or was passed
/// to an `_init` function, and that no other call uses meanwhile.
pub(crate) unsafe fn value_mut<'a, S: Opaque>(
    storage: *mut S,
) -> Result<&'a mut S::Value, ZerogStatus> {
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: checked non-null and aligned; the tag is a plain u64 the caller initialised.
    if unsafe { (&raw const (*slot).tag).read() } != S::TAG {
        return Err(ZerogStatus::NotInitialised);
    }
    // SAFETY: the tag is only set after the value was written.
    Ok(unsafe { (*slot).value.assume_init_mut() })
}

/// The value in initialised `storage`, shared.
///
/// # Safety
/// As [`value_mut`], except that other calls may read it meanwhile.
pub(crate) unsafe fn value<'a, S: Opaque>(storage: *const S) -> Result<&'a S::Value, ZerogStatus> {
    check(storage)?;
    let slot = storage.cast::<Slot<S::Value>>();
    // SAFETY: as in `value_mut`.
    if unsafe { (&raw const (*slot).tag).read() } != S::TAG {
        return Err(ZerogStatus::NotInitialised);
    }
    // SAFETY: as in `value_mut`.
    Ok(unsafe { (*slot).value.assume_init_ref() })
}
