//! The scalar type every algorithm is generic over: `f64` on the host, `f32` on a Cortex-M4F.

use nalgebra::RealField;

#[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
use crate::force_columns::PairedColumns;
use crate::force_columns::{ComponentColumns, ForceColumns};

/// A real scalar the dynamics can run in. Implemented for `f32` and `f64`, and sealed (a crate
/// outside cannot implement it; any crate can use it as a bound).
pub trait Real: RealField + Copy + Default {
    /// Converts from `f64`, rounding to the nearest representable value.
    fn lit(x: f64) -> Self;
    /// `true` for NaN.
    #[inline(always)]
    fn is_nan_value(self) -> bool {
        self.partial_cmp(&self).is_none()
    }
    /// Widens (or copies) to `f64`.
    fn to_f64(self) -> f64;
    /// Machine epsilon of the type.
    fn machine_epsilon() -> Self;

    /// `(sin self, cos self)` at a cost independent of the value (see `trig`).
    fn joint_sin_cos(self) -> (Self, Self);

    /// [`Real::joint_sin_cos`] of every element, bit for bit, evaluated together so the
    /// angles share vector instructions (see `trig`).
    fn joint_sin_cos_all<const N: usize>(x: &[Self; N]) -> ([Self; N], [Self; N]);

    /// The sign of `self` with `sign(0) = 0`, as Coulomb friction and the VS term need
    /// (`f64::signum(0.0)` is 1.0, which would inject a torque at rest). NaN maps to 0.
    /// Branch-free, so a servo step's instruction count does not depend on the velocity's sign.
    fn sign_or_zero(self) -> Self;

    /// Where the mass matrix's sweep keeps its force columns for this scalar (see
    /// `force_columns`): pairs in SSE2 registers for `f64` on x86_64, arrays by component
    /// otherwise. The store's trait is crate-private, which seals `Real`: only `f32` and
    /// `f64` implement it.
    #[doc(hidden)]
    type ForceColumns<const N: usize>: ForceColumns<Self, N>;
}

impl Real for f64 {
    #[cfg(all(target_arch = "x86_64", target_feature = "sse2"))]
    type ForceColumns<const N: usize> = PairedColumns<N>;
    #[cfg(not(all(target_arch = "x86_64", target_feature = "sse2")))]
    type ForceColumns<const N: usize> = ComponentColumns<f64, N>;

    #[inline(always)]
    fn lit(x: f64) -> Self {
        x
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn machine_epsilon() -> Self {
        f64::EPSILON
    }
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        crate::trig::sin_cos_f64(self)
    }
    #[inline(always)]
    fn joint_sin_cos_all<const N: usize>(x: &[Self; N]) -> ([Self; N], [Self; N]) {
        crate::trig::sin_cos_f64_all(x)
    }
    #[inline(always)]
    fn sign_or_zero(self) -> Self {
        ((self > 0.0) as i32 - (self < 0.0) as i32) as f64
    }
}

impl Real for f32 {
    type ForceColumns<const N: usize> = ComponentColumns<f32, N>;

    #[inline(always)]
    fn lit(x: f64) -> Self {
        x as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn machine_epsilon() -> Self {
        f32::EPSILON
    }
    #[inline(always)]
    fn joint_sin_cos(self) -> (Self, Self) {
        crate::trig::sin_cos_f32(self)
    }
    #[inline(always)]
    fn joint_sin_cos_all<const N: usize>(x: &[Self; N]) -> ([Self; N], [Self; N]) {
        crate::trig::sin_cos_f32_all(x)
    }
    #[inline(always)]
    fn sign_or_zero(self) -> Self {
        ((self > 0.0) as i32 - (self < 0.0) as i32) as f32
    }
}

#[cfg(test)]
mod tests {
    use super::Real;

    #[test]
    fn sign_of_zero_is_zero() {
        for (x, s) in [
            (2.5, 1.0),
            (-1e-30, -1.0),
            (0.0, 0.0),
            (-0.0, 0.0),
            (f64::NAN, 0.0),
            (f64::INFINITY, 1.0),
        ] {
            assert_eq!(Real::sign_or_zero(x), s, "f64 sign of {x}");
            assert_eq!(Real::sign_or_zero(x as f32), s as f32, "f32 sign of {x}");
        }
    }
}
