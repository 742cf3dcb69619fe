//! Checked access to the caller's pointers. Arrays are copied in before anything is written,
//! so an output array may alias an input array; no Rust reference to caller memory is held
//! while the caller's other arrays are read or written.

use zerog_dynamics::nalgebra::{SVector, Scalar};

use crate::status::ZerogStatus;

/// Null and alignment check (a misaligned `float` load faults on a Cortex-M's FPU).
#[inline(always)]
pub(crate) fn check<T>(pointer: *const T) -> Result<(), ZerogStatus> {
    if pointer.is_null() {
        Err(ZerogStatus::NullPointer)
    } else if !pointer.is_aligned() {
        Err(ZerogStatus::Misaligned)
    } else {
        Ok(())
    }
}

/// Copies `N` values from `pointer`.
///
/// # Safety
/// If `pointer` is non-null and aligned, it must point to `N` readable `T`.
#[inline(always)]
pub(crate) unsafe fn read_vector<T: Scalar + Copy, const N: usize>(
    pointer: *const T,
) -> Result<SVector<T, N>, ZerogStatus> {
    check(pointer)?;
    // SAFETY: checked non-null and aligned; the caller guarantees N readable values.
    let values = unsafe { pointer.cast::<[T; N]>().read() };
    Ok(SVector::from(values))
}

/// Borrows a configuration struct (all of whose bit patterns are valid: numbers and `u32`s).
///
/// # Safety
/// If `pointer` is non-null and aligned, it must point to a readable `T` that nothing writes
/// while the call runs.
#[inline(always)]
pub(crate) unsafe fn read_config<'a, T>(pointer: *const T) -> Result<&'a T, ZerogStatus> {
    check(pointer)?;
    // SAFETY: checked non-null and aligned; the caller guarantees the rest.
    Ok(unsafe { &*pointer })
}

/// Writes `N` values to `pointer`, which the caller has checked with [`check`].
///
/// # Safety
/// `pointer` must be non-null, aligned and point to `N` writable `T`.
#[inline(always)]
pub(crate) unsafe fn write_vector<T: Scalar + Copy, const N: usize>(
    pointer: *mut T,
    values: &SVector<T, N>,
) {
    // SAFETY: the caller checked the pointer and guarantees N writable values.
    unsafe { pointer.cast::<[T; N]>().write(values.data.0[0]) }
}
