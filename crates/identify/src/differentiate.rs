//! Velocities and accelerations from sampled positions by three-point central differences,
//! second-order accurate on any strictly increasing time grid. The first and last samples have
//! no centred neighbours and are dropped.

/// Derivatives of `x` sampled at `time`, for samples `1..n−1`: `(ẋ, ẍ)`, each of length
/// `n − 2` (empty when `n < 3`).
pub fn central_differences(time: &[f64], x: &[f64]) -> (Vec<f64>, Vec<f64>) {
    let n = x.len().min(time.len());
    let mut first = Vec::with_capacity(n.saturating_sub(2));
    let mut second = Vec::with_capacity(n.saturating_sub(2));
    for k in 1..n.saturating_sub(1) {
        let (d1, d2) = central_difference_at(
            [time[k - 1], time[k], time[k + 1]],
            [x[k - 1], x[k], x[k + 1]],
        );
        first.push(d1);
        second.push(d2);
    }
    (first, second)
}

/// The first and second derivatives at the middle of three samples (`t` increasing).
pub(crate) fn central_difference_at(t: [f64; 3], x: [f64; 3]) -> (f64, f64) {
    let h1 = t[1] - t[0];
    let h2 = t[2] - t[1];
    let (xm, x0, xp) = (x[0], x[1], x[2]);
    // The derivatives of the parabola through the three points, at the middle one.
    (
        (h1 * h1 * (xp - x0) + h2 * h2 * (x0 - xm)) / (h1 * h2 * (h1 + h2)),
        2.0 * (h1 * (xp - x0) - h2 * (x0 - xm)) / (h1 * h2 * (h1 + h2)),
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn exact_for_parabolas_on_uneven_grids() {
        let time = [0.0, 0.1, 0.25, 0.3, 0.5];
        let x: Vec<f64> = time.iter().map(|t| 1.0 + 2.0 * t - 3.0 * t * t).collect();
        let (v, a) = central_differences(&time, &x);
        for (k, t) in time[1..4].iter().enumerate() {
            assert!((v[k] - (2.0 - 6.0 * t)).abs() < 1e-13);
            assert!((a[k] + 6.0).abs() < 1e-11);
        }
    }

    #[test]
    fn second_order_on_a_sine() {
        // Error of the centred difference: h² x'''/6 for ẋ and h² x''''/12 for ẍ.
        let h = 1e-3;
        let time: Vec<f64> = (0..100).map(|k| k as f64 * h).collect();
        let x: Vec<f64> = time.iter().map(|t| t.sin()).collect();
        let (v, a) = central_differences(&time, &x);
        for k in 0..98 {
            let t = time[k + 1];
            assert!((v[k] - t.cos()).abs() < h * h / 6.0 * 1.01);
            assert!((a[k] + t.sin()).abs() < h * h / 12.0 * 1.01 + 1e-16 / (h * h) * 8.0);
        }
    }
}
