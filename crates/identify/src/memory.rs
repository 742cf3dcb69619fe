//! Memory checks before large allocations. A `Vec` or `faer::Mat` that cannot be allocated
//! aborts or panics; the few allocations that grow with the number of samples go through here
//! instead, so a too-large experiment gives [`IdentifyError::OutOfMemory`] with the size.

use faer::Mat;

use crate::error::IdentifyError;

/// The bytes of `count` `f64`s, or `OutOfMemory` when that overflows `usize`.
pub(crate) fn f64_bytes(count: usize, what: &dyn Fn() -> String) -> Result<usize, IdentifyError> {
    count
        .checked_mul(std::mem::size_of::<f64>())
        .filter(|b| *b <= isize::MAX as usize)
        .ok_or_else(|| IdentifyError::OutOfMemory {
            what: what(),
            bytes: usize::MAX,
        })
}

/// Checks, before a step whose buffers peak at `bytes`, that the allocator can give that much
/// now (under an address-space cap such as `ulimit -v` it refuses). The probe is released at
/// once: it only turns "too large for this machine" into a typed error before the work starts.
pub(crate) fn require_bytes(bytes: usize, what: &dyn Fn() -> String) -> Result<(), IdentifyError> {
    let mut probe: Vec<u8> = Vec::new();
    probe
        .try_reserve_exact(bytes)
        .map_err(|_| IdentifyError::OutOfMemory {
            what: what(),
            bytes,
        })
}

/// A zero `rows × cols` matrix, or `OutOfMemory` naming `what`.
pub(crate) fn zeros(
    rows: usize,
    cols: usize,
    what: &dyn Fn() -> String,
) -> Result<Mat<f64>, IdentifyError> {
    let bytes = f64_bytes(rows.saturating_mul(cols), what)?;
    let mut m = Mat::<f64>::new();
    m.try_reserve(rows, cols)
        .map_err(|_| IdentifyError::OutOfMemory {
            what: what(),
            bytes,
        })?;
    m.resize_with(rows, cols, |_, _| 0.0);
    Ok(m)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn impossible_sizes_are_typed_errors() {
        let what = || "test matrix".to_string();
        let e = zeros(usize::MAX / 4, 3, &what).unwrap_err();
        assert!(matches!(e, IdentifyError::OutOfMemory { .. }), "{e}");
        let e = require_bytes(isize::MAX as usize, &what).unwrap_err();
        assert_eq!(
            e,
            IdentifyError::OutOfMemory {
                what: "test matrix".into(),
                bytes: isize::MAX as usize
            }
        );
        assert_eq!(zeros(3, 2, &what).unwrap().nrows(), 3);
    }
}
