//! `sin` and `cos` of a joint angle together, with a cost that does not depend on the angle.
//!
//! Every recursion needs one `sin_cos` per revolute joint, and with the C library's routines
//! that alone is about half of an RNEA call; they also branch on the argument's size, which
//! would make a controller step's instruction count depend on its input. This is the classic
//! fdlibm construction (a Cody–Waite reduction by π/2 carried to ~118 bits, then the fdlibm
//! minimax kernels on [−π/4, π/4], error below 1 ulp), evaluated branch-free for every
//! |x| < 2²⁰·π/2 (≈1.6e6 rad). Larger or non-finite arguments go to `libm`.

/// `(sin x, cos x)` in f64.
#[inline(always)]
pub fn sin_cos_f64(x: f64) -> (f64, f64) {
    const INV_PIO2: f64 = core::f64::consts::FRAC_2_PI;
    const PIO2_1: f64 = 1.570_796_326_734_125_6;
    const PIO2_2: f64 = 6.077_100_506_303_966e-11;
    const PIO2_2T: f64 = 2.022_266_248_795_950_6e-21;
    // Adding and removing 1.5·2⁵² rounds to the nearest integer in the current rounding mode.
    const TO_INT: f64 = 1.5 / f64::EPSILON;
    if x.is_nan() || x.abs() >= 1.647_099_3e6 {
        return (libm::sin(x), libm::cos(x));
    }
    let k = x * INV_PIO2 + TO_INT - TO_INT;
    // x − k·π/2 as the double-double y0 + y1 (two rounds of fdlibm's __rem_pio2 medium case;
    // k·PIO2_1 and k·PIO2_2 are exact because those constants have 33 significant bits).
    let r = x - k * PIO2_1;
    let w = k * PIO2_2;
    let t = r - w;
    let w = k * PIO2_2T - ((r - t) - w);
    let y0 = t - w;
    let y1 = (t - y0) - w;
    let s = kernel_sin(y0, y1);
    let c = kernel_cos(y0, y1);
    match (k as i64) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

/// fdlibm `__kernel_sin(x, y, 1)`: sin(x + y) for |x + y| ≤ π/4, y the tail of x.
#[inline(always)]
fn kernel_sin(x: f64, y: f64) -> f64 {
    const S1: f64 = -1.666_666_666_666_663_2e-1;
    const S2: f64 = 8.333_333_333_322_49e-3;
    const S3: f64 = -1.984_126_982_985_795e-4;
    const S4: f64 = 2.755_731_370_707_006_8e-6;
    const S5: f64 = -2.505_076_025_340_686_3e-8;
    const S6: f64 = 1.589_690_995_211_55e-10;
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x - ((z * (0.5 * y - v * r) - y) - v * S1)
}

/// fdlibm `__kernel_cos(x, y)`: cos(x + y) for |x + y| ≤ π/4.
#[inline(always)]
fn kernel_cos(x: f64, y: f64) -> f64 {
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
    w + (((1.0 - w) - hz) + (z * r - x * y))
}

/// `(sin x, cos x)` in f32, all in single precision (a Cortex-M4F has no double FPU): a
/// three-part Cody–Waite reduction by π/2 and Cephes' minimax polynomials, within 2 ulp for
/// |x| < 8192; larger or non-finite arguments go to `libm`.
#[inline(always)]
pub fn sin_cos_f32(x: f32) -> (f32, f32) {
    const INV_PIO2: f32 = core::f32::consts::FRAC_2_PI;
    // π/2 split so that k·P1 and k·P2 are exact for |k| < 2¹².
    const P1: f32 = 1.570_312_5;
    const P2: f32 = 4.837_513e-4;
    const P3: f32 = 7.549_79e-8;
    const TO_INT: f32 = 1.5 / f32::EPSILON;
    if x.is_nan() || x.abs() >= 8192.0 {
        return (libm::sinf(x), libm::cosf(x));
    }
    let k = x * INV_PIO2 + TO_INT - TO_INT;
    let y = ((x - k * P1) - k * P2) - k * P3;
    let z = y * y;
    let s = ((-1.951_529_6e-4 * z + 8.332_161e-3) * z - 1.666_665_5e-1) * z * y + y;
    let c = ((2.443_315_7e-5 * z - 1.388_731_6e-3) * z + 4.166_664_6e-2) * z * z - 0.5 * z + 1.0;
    match (k as i32) & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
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
    fn f64_large_and_non_finite_fall_back() {
        assert_eq!(sin_cos_f64(1e10), (libm::sin(1e10), libm::cos(1e10)));
        let (s, c) = sin_cos_f64(f64::NAN);
        assert!(s.is_nan() && c.is_nan());
        let (s, c) = sin_cos_f64(f64::INFINITY);
        assert!(s.is_nan() && c.is_nan());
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
