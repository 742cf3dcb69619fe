//! Caller-owned storage for the library's objects. C declares an object of one of the opaque
//! types of `src/generated_abi.rs` (a `static`, or a local), whose size the header gives as a constant, and passes
//! its address; the library writes a tagged value into it. Nothing is allocated, and a step on
//! storage that no `_init` filled (a zeroed `static`, say) is refused by the tag check.
//!
//! The sizes are measured, not chosen: `src/generated_abi.rs` holds the size of each value the
//! storage holds (see `crate::law`), and a compile-time assertion in every init refuses storage
//! that is too small for the value on the target (a stale generated file).

use core::mem::MaybeUninit;

use crate::pointer::check;
use crate::status::ZerogStatus;

/// Built for the generator (feature `measure`): the storage sizes may be stale, and nothing
/// initialises storage, so the size assertions are off.
pub(crate) const MEASURING: bool = cfg!(feature = "measure");

/// What a failed size assertion says (a macro: a const panic's message must be a literal).
macro_rules! stale_sizes {
    () => {
        "a storage type is smaller than the value it holds: src/generated_abi.rs is stale; run cargo run -p zerog-ffi --features measure --bin zerog-ffi-generate"
    };
}
pub(crate) use stale_sizes;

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
/// `Result`: `build` writes that `Result` into the storage itself and returns `Ok(())` (or
/// refuses, having written nothing); on `Ok`, `place` moves the part to the slot's value (within
/// the storage) and writes the value's other fields. Why: matched in the storage, the value is
/// copied once; a returned `Result` matched on the stack would be copied a second time (the
/// compiler cannot return straight through a C caller's pointer). The tag is cleared first, so
/// storage whose `_init` failed is refused afterwards rather than left holding the old object.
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
        assert!(
            MEASURING || size_of::<Slot<S::Value>>() <= size_of::<S>(),
            stale_sizes!()
        );
        assert!(align_of::<Slot<S::Value>>() <= align_of::<S>());
        assert!(
            MEASURING || size_of::<ResultSlot<P, E>>() <= size_of::<S>(),
            stale_sizes!()
        );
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
