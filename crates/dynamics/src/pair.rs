//! Two `f64` lanes that stay in one vector register: what the mass matrix's sweep keeps its
//! force columns in (`force_columns::PairedColumns`).
//!
//! Written out because the compiler, left to vectorise the columns kept as plain arrays,
//! moves them between memory and registers in pieces of different widths (8-byte stores read
//! back by 16-byte loads, which a processor cannot forward from its store buffer and so waits
//! for). A value of this type is only ever moved whole. Together with the joint angles kept a
//! local value (`kinematics::joint_angles`) it is what makes the mass matrix fast on x86_64;
//! neither change pays alone (BENCHMARKS.md, "Mass matrix: paired force columns", has the
//! measurements).
//!
//! An SSE2 register: compiled only where the target has SSE2 (every ordinary x86_64 target;
//! not, say, `x86_64-unknown-none`, where `f64` keeps the component store). Every lane rounds
//! exactly as the scalar expression would.

use core::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_cvtsd_f64, _mm_move_sd, _mm_mul_pd, _mm_set_pd, _mm_set_sd,
    _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_sub_pd, _mm_unpackhi_pd,
};
use core::ops::{Add, Mul, Sub};

/// `[low, high]`, two `f64` computed together. `pub` only because `Real`'s column store names
/// it; the module is private, so nothing outside the crate can reach it.
#[derive(Clone, Copy, Debug)]
pub struct F64x2(__m128d);

// SAFETY (every `unsafe` block below): the intrinsics need only SSE2, which the target has
// (this module is compiled only with `target_feature = "sse2"`); the one that touches memory,
// `_mm_storeu_pd`, is given a pointer to a `[f64; 2]` borrowed mutably for the call, which is
// 16 valid bytes (unaligned access is allowed).
impl F64x2 {
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        Self(unsafe { _mm_setzero_pd() })
    }

    /// Both lanes `x`.
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        Self(unsafe { _mm_set1_pd(x) })
    }

    #[inline(always)]
    pub(crate) fn new(low: f64, high: f64) -> Self {
        Self(unsafe { _mm_set_pd(high, low) })
    }

    /// `[low, self.high()]`.
    #[inline(always)]
    pub(crate) fn with_low(self, low: f64) -> Self {
        Self(unsafe { _mm_move_sd(self.0, _mm_set_sd(low)) })
    }

    #[inline(always)]
    pub(crate) fn low(self) -> f64 {
        unsafe { _mm_cvtsd_f64(self.0) }
    }

    #[inline(always)]
    pub(crate) fn high(self) -> f64 {
        unsafe { _mm_cvtsd_f64(_mm_unpackhi_pd(self.0, self.0)) }
    }

    /// Both lanes to `to`, in one store.
    #[inline(always)]
    pub(crate) fn store(self, to: &mut [f64; 2]) {
        unsafe { _mm_storeu_pd(to.as_mut_ptr(), self.0) }
    }
}

impl Add for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Self(unsafe { _mm_add_pd(self.0, other.0) })
    }
}

impl Sub for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        Self(unsafe { _mm_sub_pd(self.0, other.0) })
    }
}

impl Mul for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        Self(unsafe { _mm_mul_pd(self.0, other.0) })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lanes_round_as_the_scalar_expressions() {
        let (a, b, c) = (0.1_f64, 1.0 / 3.0, -7.25e-3);
        let (d, e, f) = (2.0_f64.sqrt(), -1e300, 5e-324);
        let x = F64x2::new(a, d) * F64x2::new(b, e) - F64x2::new(c, f) + F64x2::splat(1.5);
        assert_eq!(x.low().to_bits(), (a * b - c + 1.5).to_bits());
        assert_eq!(x.high().to_bits(), (d * e - f + 1.5).to_bits());
        let mut out = [0.0; 2];
        F64x2::new(a, d).store(&mut out);
        assert_eq!(out, [a, d]);
        assert_eq!(
            (
                F64x2::new(a, d).with_low(b).low(),
                F64x2::new(a, d).with_low(b).high()
            ),
            (b, d)
        );
        assert_eq!((F64x2::zero().low(), F64x2::zero().high()), (0.0, 0.0));
    }
}
