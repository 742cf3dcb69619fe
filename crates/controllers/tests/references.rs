//! The reference trajectories: derivatives against finite differences, the corrected
//! eq. (15)–(17), bounds, the quintic's ends, and the compensated clock.

use zerog_controllers::*;
use zerog_dynamics::nalgebra::SVector;

type V6 = SVector<f64, 6>;

fn fourier() -> FourierTrajectory<f64, 6, 5> {
    let mut a = [[0.0; 5]; 6];
    let mut b = [[0.0; 5]; 6];
    for i in 0..6 {
        for l in 0..5 {
            a[i][l] = 0.1 * ((i * 5 + l) as f64 * 0.7).sin();
            b[i][l] = 0.1 * ((i * 5 + l) as f64 * 1.3).cos();
        }
    }
    FourierTrajectory::new(0.5, V6::from([0.1, -0.2, 0.3, 0.0, 0.5, -0.6]), a, b).unwrap()
}

/// Central differences with h = 1e-4 s: truncation error h²/6 · |third derivative| ≈ 1e-9
/// here (amplitudes ≲ 1, frequencies ≤ 2.5 rad/s), round-off 1e-16/h ≈ 1e-12; 1e-8 is loose
/// enough for both and far below a wrong sign or factor (which shows as ~1e-1).
#[test]
fn fourier_derivatives_match_finite_differences() {
    let f = fourier();
    let h = 1e-4;
    for k in 0..200 {
        let t = k as f64 * 0.173;
        let (before, at, after) = (f.sample(t - h), f.sample(t), f.sample(t + h));
        let qd = (after.q - before.q) / (2.0 * h);
        let qdd = (after.qd - before.qd) / (2.0 * h);
        assert!((qd - at.qd).amax() < 1e-8, "t = {t}: q̇ {} vs {}", qd, at.qd);
        assert!(
            (qdd - at.qdd).amax() < 1e-8,
            "t = {t}: q̈ {} vs {}",
            qdd,
            at.qdd
        );
    }
}

#[test]
fn fourier_start_values_follow_the_corrected_eq_15_to_17() {
    let f = fourier();
    let s = f.sample(0.0);
    let wf = 0.5;
    for i in 0..6 {
        let (mut q0, mut qd0, mut qdd0) = (f.offset()[i], 0.0, 0.0);
        let t1 = f.sample(1.0); // a later instant with the direct eq. (10)
        let mut q1 = f.offset()[i];
        for l in 1..=5 {
            let (a, b) = (
                0.1 * ((i * 5 + l - 1) as f64 * 0.7).sin(),
                0.1 * ((i * 5 + l - 1) as f64 * 1.3).cos(),
            );
            let w = wf * l as f64;
            q0 -= b / w;
            qd0 += a;
            qdd0 += w * b;
            q1 += a / w * w.sin() - b / w * w.cos();
        }
        assert!((s.q[i] - q0).abs() < 1e-14);
        assert!((s.qd[i] - qd0).abs() < 1e-14);
        assert!((s.qdd[i] - qdd0).abs() < 1e-14);
        // The offset stands once, outside the sum: the paper's form would add it five times.
        assert!((t1.q[i] - q1).abs() < 1e-13);
    }
    // starting_at puts q(0) where asked.
    let start = V6::from([0.2, 0.1, -0.1, 0.3, -0.2, 0.0]);
    let mut a = [[0.0; 5]; 6];
    let mut b = [[0.0; 5]; 6];
    a[0] = [0.1, -0.1, 0.0, 0.0, 0.0];
    b[0] = [0.2, -0.1, 0.0, 0.0, 0.0]; // Σ l b = 0
    let g = FourierTrajectory::<f64, 6, 5>::starting_at(0.5, start, a, b).unwrap();
    let s = g.sample(0.0);
    assert!((s.q - start).amax() < 1e-15);
    assert_eq!(s.qd, V6::zeros(), "Σ a = 0: starts at rest");
    assert!(s.qdd.amax() < 1e-15, "Σ l b = 0: no initial acceleration");
}

#[test]
fn fourier_peaks_bound_every_sample_and_are_reached() {
    let f = fourier();
    let p = f.peaks();
    let mut seen = (V6::zeros(), V6::zeros(), V6::zeros());
    for k in 0..=100_000 {
        let s = f.sample(k as f64 * f.period() / 100_000.0);
        seen.0 = seen.0.sup(&(s.q - f.offset()).abs());
        seen.1 = seen.1.sup(&s.qd.abs());
        seen.2 = seen.2.sup(&s.qdd.abs());
    }
    for (bound, max) in [
        (p.position_amplitude, seen.0),
        (p.velocity, seen.1),
        (p.acceleration, seen.2),
    ] {
        for i in 0..6 {
            assert!(max[i] <= bound[i] * (1.0 + 1e-12));
            // Conservative, but not absurdly (the harmonics' phases never all align exactly).
            assert!(
                max[i] >= 0.3 * bound[i],
                "joint {i}: {} vs {}",
                max[i],
                bound[i]
            );
        }
    }
}

#[test]
fn fourier_in_f32_agrees_with_f64() {
    let f = fourier();
    let g = f.cast::<f32>();
    for k in 0..100 {
        let t = k as f64 * 0.3;
        let (a, b) = (f.sample(t), g.sample(t as f32));
        // f32 round-off: ~10 operations on values ≲ 3, ulp 2.4e-7 each.
        assert!((a.q - b.q.map(f64::from)).amax() < 1e-5);
        assert!((a.qdd - b.qdd.map(f64::from)).amax() < 1e-5);
    }
}

#[test]
fn quintic_moves_rest_to_rest_and_holds_outside() {
    let start = V6::from([0.0, 0.1, 0.2, 0.3, 0.4, 0.5]);
    let goal = V6::from([1.0, -0.5, 0.2, 2.3, 0.0, -1.5]);
    let m = QuinticMove::new(start, goal, 1.0, 2.0).unwrap();
    for t in [-5.0, 0.0, 1.0] {
        assert_eq!(m.sample(t), ReferenceSample::at_rest(start));
    }
    for t in [3.0, 4.0, 1e6] {
        let s = m.sample(t);
        assert!((s.q - goal).amax() < 1e-15);
        assert_eq!(s.qd, V6::zeros());
        assert!(s.qdd.amax() < 1e-12);
    }
    let mid = m.sample(2.0);
    assert!((mid.q - (start + goal) / 2.0).amax() < 1e-15);
    let h = 1e-5;
    let mut peak_v = V6::zeros();
    let mut peak_a = V6::zeros();
    for k in 1..2000 {
        let t = 1.0 + k as f64 * 1e-3;
        let (before, at, after) = (m.sample(t - h), m.sample(t), m.sample(t + h));
        assert!(((after.q - before.q) / (2.0 * h) - at.qd).amax() < 1e-8);
        assert!(((after.qd - before.qd) / (2.0 * h) - at.qdd).amax() < 1e-7);
        peak_v = peak_v.sup(&at.qd.abs());
        peak_a = peak_a.sup(&at.qdd.abs());
    }
    // Sampled at 1 ms the peaks are met to within (1 ms / 2 s)² of curvature: 1e-5.
    assert!((peak_v - m.peak_velocity()).amax() < 1e-5);
    assert!((peak_a - m.peak_acceleration()).amax() < 1e-4);
}

#[test]
fn hold_holds() {
    let p = V6::from([0.1, 0.2, 0.3, 0.4, 0.5, 0.6]);
    let h = Hold::new(p).unwrap();
    assert_eq!(h.sample(123.0), ReferenceSample::at_rest(p));
}

#[test]
fn the_clock_sums_periods_without_f32_drift() {
    let mut clock = Clock::<f32>::new(0.0);
    assert_eq!(clock.tick(1e-3), 0.0, "the first tick samples the start");
    let mut naive = 0.0f32;
    for _ in 0..30_000 {
        clock.tick(1e-3);
        naive += 1e-3;
    }
    // 30 000 periods of f32(1e-3) = 30.000 000 142 s exactly; ulp(30) = 1.9e-6.
    let exact = 30_000.0 * f64::from(1e-3f32);
    assert!(
        (f64::from(clock.time()) - exact).abs() <= 2e-6,
        "{}",
        clock.time()
    );
    // The positive control: the plain sum has drifted by far more.
    assert!((f64::from(naive) - exact).abs() > 1e-4, "{naive}");
}

/// Finite numbers whose trajectory overflows are refused at construction (a typed error), so
/// that no sample of a reference that was built is NaN or infinite.
#[test]
fn references_whose_samples_would_overflow_are_refused() {
    let a = [[0.1; 3]; 6];
    let tiny = FourierTrajectory::new(1e-310, V6::zeros(), a, a);
    assert!(
        matches!(tiny, Err(ConfigError::NotFinite { what, joint: Some(0) }) if what.contains("peak position")),
        "{tiny:?}"
    );
    let huge = FourierTrajectory::new(0.5, V6::zeros(), [[1e200; 3]; 6], a);
    assert!(
        matches!(huge, Err(ConfigError::NotFinite { .. })),
        "{huge:?}"
    );
    let fast = FourierTrajectory::new(1e300, V6::zeros(), [[1e10; 3]; 6], a);
    assert!(
        matches!(fast, Err(ConfigError::NotFinite { what, .. }) if what.contains("acceleration")),
        "{fast:?}"
    );
    // Each peak finite, the offset plus the position amplitude not.
    let far = FourierTrajectory::new(
        1e-157,
        V6::repeat(1.7e308),
        [[1e150; 3]; 6],
        [[1e150; 3]; 6],
    );
    assert!(
        matches!(far, Err(ConfigError::NotFinite { what, .. }) if what.contains("peak position")),
        "{far:?}"
    );
    assert!(FourierTrajectory::new(0.5, V6::repeat(1.7e308), a, a).is_ok());
    // Large but representable is a trajectory, and its samples are finite.
    let big = FourierTrajectory::new(1e-3, V6::zeros(), [[1e100; 3]; 6], a).unwrap();
    let s = big.sample(123.0);
    assert!(s.q.iter().chain(&s.qd).chain(&s.qdd).all(|x| x.is_finite()));

    let across = QuinticMove::new(V6::repeat(-1e308), V6::repeat(1e308), 0.0, 1.0);
    assert!(
        matches!(across, Err(ConfigError::NotFinite { what, .. }) if what.contains("goal")),
        "{across:?}"
    );
    let instant = QuinticMove::new(V6::zeros(), V6::repeat(1.0), 0.0, 1e-300);
    assert!(
        matches!(instant, Err(ConfigError::NotFinite { what, .. }) if what.contains("acceleration")),
        "{instant:?}"
    );
    let ok = QuinticMove::new(V6::zeros(), V6::repeat(1.0), 0.0, 1e-3).unwrap();
    let s = ok.sample(5e-4);
    assert!(s.q.iter().chain(&s.qd).chain(&s.qdd).all(|x| x.is_finite()));
}
