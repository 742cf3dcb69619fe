//! Two `f64` lanes that stay in one vector register: what the mass matrix's sweep keeps its
//! force columns in (`force_columns::PairedColumns`).
//!
//! Written out because the compiler, left to vectorise the columns kept as plain arrays,
//! moves them between memory and registers in pieces of different widths (8-byte stores read
//! back by 16-byte loads, which a processor cannot forward from its store buffer and so waits
//! for: the likely cost). A value of this type is only ever moved whole. With the joint
//! rotations kept a local value too (`kinematics::joint_rotations`) this took the KR210's
//! mass matrix from 146 to 117 ns on the development machine; either change alone gained
//! under 5 %.
//!
//! On x86_64 this is an SSE2 register (part of the x86_64 baseline, so always present); on
//! other targets a plain pair with the same arithmetic, lane by lane. Both round every lane
//! exactly as the scalar expression would.

#[cfg(target_arch = "x86_64")]
use core::arch::x86_64::{
    __m128d, _mm_add_pd, _mm_cvtsd_f64, _mm_move_sd, _mm_mul_pd, _mm_set_pd, _mm_set_sd,
    _mm_set1_pd, _mm_setzero_pd, _mm_storeu_pd, _mm_sub_pd, _mm_unpackhi_pd,
};
use core::ops::{Add, Mul, Sub};

/// `[low, high]`, two `f64` computed together.
#[derive(Clone, Copy, Debug)]
pub(crate) struct F64x2(
    #[cfg(target_arch = "x86_64")] __m128d,
    #[cfg(not(target_arch = "x86_64"))] [f64; 2],
);

// SAFETY (every `unsafe` block below): the intrinsics need only SSE2, which every x86_64
// processor has (it is in the target's baseline feature set); the one that touches memory,
// `_mm_storeu_pd`, is given a pointer to a `[f64; 2]` borrowed mutably for the call, which is
// 16 valid bytes (unaligned access is allowed).
#[cfg(target_arch = "x86_64")]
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

#[cfg(target_arch = "x86_64")]
impl Add for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Self(unsafe { _mm_add_pd(self.0, other.0) })
    }
}

#[cfg(target_arch = "x86_64")]
impl Sub for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        Self(unsafe { _mm_sub_pd(self.0, other.0) })
    }
}

#[cfg(target_arch = "x86_64")]
impl Mul for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        Self(unsafe { _mm_mul_pd(self.0, other.0) })
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl F64x2 {
    #[inline(always)]
    pub(crate) fn zero() -> Self {
        Self([0.0; 2])
    }

    /// Both lanes `x`.
    #[inline(always)]
    pub(crate) fn splat(x: f64) -> Self {
        Self([x; 2])
    }

    #[inline(always)]
    pub(crate) fn new(low: f64, high: f64) -> Self {
        Self([low, high])
    }

    /// `[low, self.high()]`.
    #[inline(always)]
    pub(crate) fn with_low(self, low: f64) -> Self {
        Self([low, self.0[1]])
    }

    #[inline(always)]
    pub(crate) fn low(self) -> f64 {
        self.0[0]
    }

    #[inline(always)]
    pub(crate) fn high(self) -> f64 {
        self.0[1]
    }

    /// Both lanes to `to`.
    #[inline(always)]
    pub(crate) fn store(self, to: &mut [f64; 2]) {
        *to = self.0;
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl Add for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn add(self, other: Self) -> Self {
        Self([self.0[0] + other.0[0], self.0[1] + other.0[1]])
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl Sub for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn sub(self, other: Self) -> Self {
        Self([self.0[0] - other.0[0], self.0[1] - other.0[1]])
    }
}

#[cfg(not(target_arch = "x86_64"))]
impl Mul for F64x2 {
    type Output = Self;
    #[inline(always)]
    fn mul(self, other: Self) -> Self {
        Self([self.0[0] * other.0[0], self.0[1] * other.0[1]])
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
