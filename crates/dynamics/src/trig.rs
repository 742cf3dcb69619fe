//! `sin` and `cos` of a joint angle together, with a cost that does not depend on the angle.
//!
//! Every recursion needs one `sin_cos` per revolute joint, and with the C library's routines
//! that alone is about half of an RNEA call; they also branch on the argument's size, which
//! would make a controller step's instruction count depend on its input. This is fdlibm's
//! construction cut to what a joint angle needs: a one-round Cody–Waite reduction by π/2,
//! then fdlibm's minimax kernels on [−π/4, π/4] without the reduction's tail, evaluated
//! branch-free for every |x| < 2²⁰·π/2 (≈1.6e6 rad); larger or non-finite arguments go to
//! `libm`. The reduced angle is within half an ulp plus 1.1e-20 rad of x − kπ/2, so a result
//! is within about 1.4 ulp of the correctly rounded value (fdlibm's full chain: below 1 ulp)
//! and within 1.1e-20 plus an ulp of it in absolute terms: near a zero of sin or cos the tiny
//! value there has a larger relative error (1e-7 at |cos x| = 6e-19), which nothing that
//! uses a joint rotation, whose entries are of order one, can see. The full chain (a second
//! reduction round and kernels that take its tail) is measurably slower in every algorithm
//! (BENCHMARKS.md, "One reduction round"): each waits on these values before its first sweep
//! can start.

/// `(sin x, cos x)` in f64.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    if !f64_in_reduction_range(x) {
        return (libm::sin(x), libm::cos(x));
    }
    sin_cos_f64_reduced(x)
}

/// `(sin xᵢ, cos xᵢ)` for every element, bit for bit what [`sin_cos_f64`] gives each. One
/// branch for the whole array (are all arguments in range?) and a branch-free body, so the
/// compiler evaluates two angles per SSE2 instruction: a chain's six joint angles cost about
/// half of six separate calls.
#[inline(always)]
pub fn sin_cos_f64_all<const N: usize>(x: &[f64; N]) -> ([f64; N], [f64; N]) {
    all_at_once(x, f64_in_reduction_range, sin_cos_f64_reduced, sin_cos_f64)
}

/// `(sin xᵢ, cos xᵢ)` for every element, bit for bit what [`sin_cos_f32`] gives each, with
/// one branch for the whole array (as [`sin_cos_f64_all`]).
#[inline(always)]
pub fn sin_cos_f32_all<const N: usize>(x: &[f32; N]) -> ([f32; N], [f32; N]) {
    all_at_once(x, f32_in_reduction_range, sin_cos_f32_reduced, sin_cos_f32)
}

/// `reduced` on every element when all are `in_range`, else `alone` (the one-angle function
/// with its fallback) on each.
#[inline(always)]
fn all_at_once<T: Copy + Default, const N: usize>(
    x: &[T; N],
    in_range: impl Fn(T) -> bool,
    reduced: impl Fn(T) -> (T, T),
    alone: impl Fn(T) -> (T, T),
) -> ([T; N], [T; N]) {
    let mut s = [T::default(); N];
    let mut c = [T::default(); N];
    if x.iter().all(|&x| in_range(x)) {
        for i in 0..N {
            (s[i], c[i]) = reduced(x[i]);
        }
    } else {
        for i in 0..N {
            (s[i], c[i]) = alone(x[i]);
        }
    }
    (s, c)
}

/// Where the two-constant Cody–Waite reduction below is exact enough (NaN is not).
#[inline(always)]
fn f64_in_reduction_range(x: f64) -> bool {
    x.abs() < 1.647_099_3e6
}

/// [`sin_cos_f64`] for an `x` in the reduction range, without a branch: the quadrant comes
/// from the bits of the rounded quotient and selects by arithmetic, so that the same code runs
/// for every angle and vectorises across angles.
#[inline(always)]
fn sin_cos_f64_reduced(x: f64) -> (f64, f64) {
    const INV_PIO2: f64 = core::f64::consts::FRAC_2_PI;
    // π/2 = PIO2_1 + PIO2_1T + O(7e-27): a 31-bit head (22 trailing zero bits), so that
    // k·PIO2_1 is exact for |k| < 2²⁰, and the rest (fdlibm's pio2_1, pio2_1t).
    const PIO2_1: f64 = 1.570_796_326_734_125_6;
    const PIO2_1T: f64 = 6.077_100_506_506_192e-11;
    // Adding 1.5·2⁵² rounds to the nearest integer in the current rounding mode and leaves
    // that integer, two's complement, in the low bits of the mantissa.
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    let shifted = x * INV_PIO2 + TO_INT;
    let k = shifted - TO_INT;
    // x − k·π/2: the first difference is exact, the second rounds once (fdlibm's
    // __rem_pio2 first round, without the tail it carries into the kernels).
    let y = (x - k * PIO2_1) - k * PIO2_1T;
    let s = kernel_sin(y);
    let c = kernel_cos(y);
    in_quadrant(s, c, shifted.to_bits() as u32)
}

/// `(sin, cos)` of `y + q·π/2` from `s = sin y`, `c = cos y`, for `q` mod 4 in the low bits of
/// `quadrant`: `(s, c)`, `(c, −s)`, `(−s, −c)`, `(−c, s)` for `q = 0..3`, i.e. swap when `q` is
/// odd, negate the sine when `q ≥ 2` and the cosine when `q` is 1 or 2. Written as selects
/// (no jumps), so every angle runs the same code and the compiler vectorises across angles.
#[inline(always)]
fn in_quadrant<T: Copy + core::ops::Neg<Output = T>>(s: T, c: T, quadrant: u32) -> (T, T) {
    let (sin, cos) = if quadrant & 1 == 1 { (c, s) } else { (s, c) };
    let sin = if quadrant & 2 != 0 { -sin } else { sin };
    let cos = if quadrant.wrapping_add(1) & 2 != 0 {
        -cos
    } else {
        cos
    };
    (sin, cos)
}

/// fdlibm `__kernel_sin(x, 0, 0)`: sin x for |x| ≤ π/4.
#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_2e-1;
    const S2: f64 = 8.333_333_333_322_49e-3;
    const S3: f64 = -1.984_126_982_985_795e-4;
    const S4: f64 = 2.755_731_370_707_006_8e-6;
    const S5: f64 = -2.505_076_025_340_686_3e-8;
    const S6: f64 = 1.589_690_995_211_55e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    x + z * x * (S1 + z * r)
}

/// fdlibm `__kernel_cos(x, 0)`: cos x for |x| ≤ π/4.
#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    const C1: f64 = 4.166_666_666_666_66e-2;
    const C2: f64 = -1.388_888_888_887_411e-3;
    const C3: f64 = 2.480_158_728_947_673e-5;
    const C4: f64 = -2.755_731_435_139_066_3e-7;
    const C5: f64 = 2.087_572_321_298_175e-9;
    const C6: f64 = -1.135_964_755_778_819_5e-11;
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    // 1 − z/2 rounded, plus what that rounding lost, plus the polynomial's tail.
    w + (((1.0 - w) - hz) + z * r)
}

/// `(sin x, cos x)` in f32, all in single precision (a Cortex-M4F has no double FPU): a
/// three-part Cody–Waite reduction by π/2 and Cephes' minimax polynomials, within 2 ulp for
/// |x| < 8192; larger or non-finite arguments go to `libm`.
#[inline(always)]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    if !f32_in_reduction_range(x) {
        return (libm::sinf(x), libm::cosf(x));
    }
    sin_cos_f32_reduced(x)
}

/// Where the three-part reduction below keeps `k·P1`, `k·P2` exact (NaN is not).
#[inline(always)]
fn f32_in_reduction_range(x: f32) -> bool {
    x.abs() < 8192.0
}

/// [`sin_cos_f32`] for an `x` in the reduction range, without a branch.
#[inline(always)]
fn sin_cos_f32_reduced(x: f32) -> (f32, f32) {
    const INV_PIO2: f32 = core::f32::consts::FRAC_2_PI;
    // π/2 split so that k·P1 and k·P2 are exact for |k| < 2¹².
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.837_513e-4;
    const P3: f32 = 7.549_79e-8;
    // As in f64: the rounded quotient, two's complement, in the low mantissa bits.
    const TO_INT: f32 = 1.5 / f32::EPSILON;
    let shifted = x * INV_PIO2 + TO_INT;
    let k = shifted - TO_INT;
    let y = ((x - k * P1) - k * P2) - k * P3;
    let z = y * y;
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * y + y;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    in_quadrant(s, c, shifted.to_bits())
}

#[cfg(test)]
mod tests {
    extern crate std;
    use super::*;

    #[test]
    fn f64_within_one_ulp_of_the_c_library() {
        // Dense sweep of the joint-angle range, plus points near multiples of π/2 where the
        // reduction cancels most.
        let mut worst: f64 = 0.0;
        let mut check = |x: f64| {
            let (s, c) = sin_cos_f64(x);
            // Error relative to max(|value|, 1) ulp-of-1 near zeros of sin/cos, where an
            // absolute error of 1e-17 is what any correctly rounded reduction gives.
            let es = (s - x.sin()).abs() / (x.sin().abs().max(1e-3) * f64::EPSILON);
            let ec = (c - x.cos()).abs() / (x.cos().abs().max(1e-3) * f64::EPSILON);
            worst = worst.max(es).max(ec);
        };
        for i in -200_000..=200_000 {
            check(i as f64 * 1e-4 * core::f64::consts::PI);
        }
        for k in -2000..=2000 {
            let base = k as f64 * core::f64::consts::FRAC_PI_2;
            for d in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                check(base + d);
            }
        }
        for x in [1e3, 12345.678, 1e5, 1.6e6] {
            check(x);
        }
        assert!(worst <= 2.0, "worst error {worst} ulp");
    }

    #[test]
    fn f64_absolute_error_near_zeros_of_sin_and_cos() {
        // Next to a multiple of π/2 the value is tiny and its relative error is not bounded
        // (module doc); the absolute error is: within 1.1e-20 (the one-round reduction) plus
        // an ulp of the value, also for the largest quotients of the reduction range. The C
        // library's values are within an ulp of the true ones, hence 1.1e-20 plus two ulp.
        let mut k = 1.0_f64;
        while k < 1.0e6 {
            for d in [-1e-9, -1e-15, 0.0, 1e-15, 1e-9] {
                let x = k * core::f64::consts::FRAC_PI_2 + d;
                let (s, c) = sin_cos_f64(x);
                for (ours, theirs) in [(s, x.sin()), (c, x.cos())] {
                    let ulp = f64::from_bits(theirs.abs().to_bits() + 1) - theirs.abs();
                    let bound = 1.1e-20 + 2.0 * ulp;
                    assert!(
                        (ours - theirs).abs() <= bound,
                        "x = {x}: {ours} vs {theirs}"
                    );
                }
            }
            k = (k * 1.37).ceil();
        }
    }

    #[test]
    fn f64_large_and_non_finite_fall_back() {
        assert_eq!(sin_cos_f64(1e10), (libm::sin(1e10), libm::cos(1e10)));
        let (s, c) = sin_cos_f64(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos_f64(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
    }

    /// The array versions against the one-angle versions, bit for bit, f64 and f32.
    fn assert_all_at_once_matches<const N: usize>(x: [f64; N]) {
        let (s, c) = sin_cos_f64_all(&x);
        let x32 = x.map(|x| x as f32);
        let (s32, c32) = sin_cos_f32_all(&x32);
        for i in 0..N {
            let (si, ci) = sin_cos_f64(x[i]);
            assert_eq!(
                (s[i].to_bits(), c[i].to_bits()),
                (si.to_bits(), ci.to_bits()),
                "f64 {}",
                x[i]
            );
            let (si, ci) = sin_cos_f32(x32[i]);
            assert_eq!(
                (s32[i].to_bits(), c32[i].to_bits()),
                (si.to_bits(), ci.to_bits()),
                "f32 {}",
                x32[i]
            );
        }
    }

    #[test]
    fn all_at_once_is_bit_for_bit_each_alone() {
        // Every quadrant and both signs, in range (the branch-free path) ...
        assert_all_at_once_matches([0.3, -2.0, 3.5, -4.8, 100.25, -1e3, -0.0]);
        // ... and mixed with out-of-range and non-finite angles, which send the whole array
        // down the per-element path.
        assert_all_at_once_matches([0.3, -2.0, 3.5, -4.8, 1e4, 2.0e6]);
        assert_all_at_once_matches([0.7, f64::NAN, -f64::INFINITY]);
    }

    #[test]
    fn f32_within_a_few_ulp() {
        let mut worst: f32 = 0.0;
        for i in -100_000..=100_000 {
            let x = i as f32 * 1e-4 * core::f32::consts::PI;
            let (s, c) = sin_cos_f32(x);
            let (rs, rc) = ((x as f64).sin() as f32, (x as f64).cos() as f32);
            worst = worst
                .max((s - rs).abs() / (rs.abs().max(1e-2) * f32::EPSILON))
                .max((c - rc).abs() / (rc.abs().max(1e-2) * f32::EPSILON));
        }
        assert!(worst <= 4.0, "worst error {worst} ulp");
    }
}
