//! A real clock onto a uniform grid. Logged stamps jitter around their period and some samples
//! are dropped; the position filter, the differentiation on the grid and the decimation all
//! assume a uniform period, so such a record is resampled first.
//!
//! The method, and why:
//! - **The grid**: `t₀ + k·T` over the log's span. By default `T` is the median interval of the
//!   stamps: the nominal period, which neither jitter (symmetric around it) nor dropped samples
//!   (which lengthen the mean, not the median) move.
//! - **Anti-alias rule**: the grid is never coarser than the log on average (`T` at most the
//!   mean interval; a coarser `T` is refused). Interpolation does not low-pass, so sampling it
//!   more coarsely would fold what the log holds above the new Nyquist frequency into the band;
//!   a lower rate is reached after, by `Processing::decimation`, whose low-pass is the
//!   anti-alias filter. When the log's mean rate is below the grid's (dropped samples, or a finer
//!   `T` asked for), the grid still samples every interval at least as finely as the log, which
//!   adds no alias, and the gap limit bounds how far a grid point is from a measured one.
//! - **Interpolation**: a natural cubic spline through the stamps, the same for every signal
//!   (positions, torques, measured velocities and accelerations alike). It is C², so the
//!   second differences the pipeline takes of the positions see no kinks at the old stamps
//!   (linear interpolation puts one at each, an acceleration spike the filter must remove), and
//!   its error is `O(h⁴)` in the interior. The natural end condition only affects the first and
//!   last few samples, which the processing's `border` trims.
//! - **Gaps**: an interval longer than `max_gap_periods · T` is an error naming the samples: a
//!   spline across it would invent the motion there.
//!
//! Written here rather than taken from a crate: the interpolation crates at hand either have no
//! natural spline on non-uniform knots or bring a matrix library of their own, and the spline's
//! tridiagonal system depends only on the stamps, so it is factored once and reused for every
//! signal of the record.

use crate::error::{IdentifyError, require};
use crate::record::ExperimentRecord;

/// How an experiment's clock is taken (see the module documentation for the method).
#[derive(Clone, Debug, PartialEq)]
pub enum ClockHandling {
    /// The stamps as logged: filtering and decimation then require them uniform (within
    /// `Processing::uniform_tolerance`), and without either the derivatives are taken on them.
    AsLogged,
    /// Resampled onto a uniform grid when the stamps are not uniform (the default).
    Resample(ResampleOptions),
}

impl Default for ClockHandling {
    fn default() -> Self {
        Self::Resample(ResampleOptions::default())
    }
}

/// Options of the resampling onto a uniform clock.
#[derive(Clone, Debug, PartialEq)]
pub struct ResampleOptions {
    /// The grid's period (s); `None` (default): the median interval of the stamps.
    pub period: Option<f64>,
    /// The longest interval between two stamps, in grid periods (default 5): a longer one is a
    /// [`IdentifyError::ClockGap`].
    pub max_gap_periods: f64,
    /// Stamps within this many periods of the uniform grid of their mean period are taken as
    /// uniform and left as they are (default 1e-6, `Processing::uniform_tolerance`'s default).
    pub uniform_tolerance: f64,
}

impl Default for ResampleOptions {
    fn default() -> Self {
        Self {
            period: None,
            max_gap_periods: 5.0,
            uniform_tolerance: 1e-6,
        }
    }
}

/// What was done to an experiment's clock.
#[derive(Clone, Debug, PartialEq)]
pub struct ClockReport {
    /// `true` when the samples were interpolated onto a new grid.
    pub resampled: bool,
    /// Samples in the log.
    pub samples_in: usize,
    /// Samples after (the same as `samples_in` when not resampled).
    pub samples_out: usize,
    /// The log's mean interval (s).
    pub mean_period: f64,
    /// The log's median interval (s).
    pub median_period: f64,
    /// The period of the samples after (s): the grid's, or the log's mean when not resampled.
    pub period: f64,
    /// The log's longest interval (s).
    pub largest_gap: f64,
    /// The sample that ends it (0-based).
    pub largest_gap_index: usize,
    /// The log's largest distance from the uniform grid of its mean period (s).
    pub largest_deviation: f64,
}

impl std::fmt::Display for ClockReport {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        if self.resampled {
            write!(
                f,
                "resampled {} samples (mean period {:.6e} s, median {:.6e} s, largest gap {:.6e} s before sample {}) onto {} samples at {:.6e} s by a natural cubic spline",
                self.samples_in,
                self.mean_period,
                self.median_period,
                self.largest_gap,
                self.largest_gap_index,
                self.samples_out,
                self.period
            )
        } else {
            write!(
                f,
                "{} samples on a uniform clock of period {:.6e} s (not resampled)",
                self.samples_in, self.period
            )
        }
    }
}

impl ExperimentRecord {
    /// The record on a uniform clock, as `handling` says, and what was done. A record already
    /// uniform (within the tolerance) comes back unchanged; so does every record with
    /// [`ClockHandling::AsLogged`].
    pub fn on_uniform_clock(
        self,
        handling: &ClockHandling,
    ) -> Result<(Self, ClockReport), IdentifyError> {
        let stats = ClockStats::of(self.time());
        let unchanged = |record: Self, stats: &ClockStats| {
            let report = stats.report(false, record.len(), stats.mean);
            Ok((record, report))
        };
        let options = match handling {
            ClockHandling::AsLogged => return unchanged(self, &stats),
            ClockHandling::Resample(options) => options,
        };
        require(
            options.max_gap_periods >= 1.0 && options.max_gap_periods.is_finite(),
            "max_gap_periods",
            options.max_gap_periods,
            "a finite number of periods >= 1",
        )?;
        require(
            options.uniform_tolerance >= 0.0 && options.uniform_tolerance.is_finite(),
            "uniform_tolerance",
            options.uniform_tolerance,
            "a finite number >= 0",
        )?;
        let deviation = self.clock_deviation();
        if deviation.largest <= options.uniform_tolerance * deviation.period + deviation.resolution
        {
            return unchanged(self, &stats);
        }
        let period = match options.period {
            None => stats.median,
            Some(p) => {
                require(
                    p > 0.0 && p.is_finite(),
                    "resampling period",
                    p,
                    "a finite period > 0 s",
                )?;
                // The anti-alias rule (module documentation); the tiny allowance is for a
                // nominal period that the float mean of the stamps misses by rounding.
                require(
                    p <= stats.mean * (1.0 + 1e-9),
                    "resampling period",
                    format!("{p} s"),
                    &format!(
                        "at most the log's mean interval {:.6e} s (a coarser grid aliases; reduce the rate after with the processing's decimation, which filters first)",
                        stats.mean
                    ),
                )?;
                p
            }
        };
        let limit = options.max_gap_periods * period;
        let t = self.time();
        if let Some(k) = (1..t.len()).find(|&k| t[k] - t[k - 1] > limit) {
            return Err(IdentifyError::ClockGap {
                index: k,
                previous: t[k - 1],
                value: t[k],
                limit,
            });
        }
        let t0 = t[0];
        let span = t[t.len() - 1] - t0;
        // The last grid point within the span (a hair of rounding allowed, then clamped to
        // the last stamp so no point is extrapolated).
        let count = (span / period * (1.0 + 1e-12)).floor() as usize + 1;
        if count < 2 {
            return Err(IdentifyError::TooFewSamples {
                what: format!("resampled record (span {span} s at period {period} s)"),
                needed: 2,
                found: count,
            });
        }
        let grid: Vec<f64> = (0..count)
            .map(|k| (t0 + k as f64 * period).min(t[t.len() - 1]))
            .collect();
        let spline = NaturalSpline::new(t);
        let resample = |signal: &[Vec<f64>]| -> Vec<Vec<f64>> {
            signal.iter().map(|y| spline.evaluate(y, &grid)).collect()
        };
        let q = resample(self.q());
        let mut record = ExperimentRecord::new(grid.clone(), q)?;
        if let Some(qd) = self.qd() {
            record = record.with_velocities(resample(qd))?;
        }
        if let Some(qdd) = self.qdd() {
            record = record.with_accelerations(resample(qdd))?;
        }
        if let Some(tau) = self.tau() {
            record = record.with_torques(resample(tau))?;
        }
        let report = stats.report(true, record.len(), period);
        Ok((record, report))
    }
}

/// The intervals of a log, summarised.
struct ClockStats {
    samples: usize,
    mean: f64,
    median: f64,
    largest: f64,
    largest_index: usize,
    deviation: f64,
}

impl ClockStats {
    fn of(t: &[f64]) -> Self {
        let n = t.len();
        let mut intervals: Vec<f64> = t.windows(2).map(|w| w[1] - w[0]).collect();
        let (largest_index, largest) = intervals.iter().enumerate().fold(
            (1, 0.0),
            |(bi, b), (i, &d)| {
                if d > b { (i + 1, d) } else { (bi, b) }
            },
        );
        let mean = (t[n - 1] - t[0]) / (n - 1) as f64;
        let middle = intervals.len() / 2;
        let (_, median, _) = intervals.select_nth_unstable_by(middle, f64::total_cmp);
        let median = *median;
        let deviation = t.iter().enumerate().fold(0.0_f64, |m, (k, x)| {
            m.max((x - t[0] - k as f64 * mean).abs())
        });
        Self {
            samples: n,
            mean,
            median,
            largest,
            largest_index,
            deviation,
        }
    }

    fn report(&self, resampled: bool, samples_out: usize, period: f64) -> ClockReport {
        ClockReport {
            resampled,
            samples_in: self.samples,
            samples_out,
            mean_period: self.mean,
            median_period: self.median,
            period,
            largest_gap: self.largest,
            largest_gap_index: self.largest_index,
            largest_deviation: self.deviation,
        }
    }
}

/// A natural cubic spline on fixed knots: the tridiagonal system for the knots' second
/// derivatives, factored once (Thomas algorithm) for every signal sampled at them.
struct NaturalSpline<'a> {
    knots: &'a [f64],
    /// The forward sweep's modified diagonal, inverted, for the inner knots `1..n-1`.
    inverse_pivot: Vec<f64>,
}

impl<'a> NaturalSpline<'a> {
    fn new(knots: &'a [f64]) -> Self {
        let n = knots.len();
        let h = |i: usize| knots[i + 1] - knots[i];
        let mut inverse_pivot = Vec::with_capacity(n.saturating_sub(2));
        // Row i (1..n-1): h[i-1] M[i-1] + 2(h[i-1] + h[i]) M[i] + h[i] M[i+1] = rhs[i].
        for i in 1..n.saturating_sub(1) {
            let mut pivot = 2.0 * (h(i - 1) + h(i));
            if i > 1 {
                pivot -= h(i - 1) * h(i - 1) * inverse_pivot[i - 2];
            }
            inverse_pivot.push(1.0 / pivot);
        }
        Self {
            knots,
            inverse_pivot,
        }
    }

    /// The second derivatives at the knots of the spline through `y`.
    fn second_derivatives(&self, y: &[f64]) -> Vec<f64> {
        let t = self.knots;
        let n = t.len();
        let h = |i: usize| t[i + 1] - t[i];
        let mut m = vec![0.0; n];
        if n < 3 {
            return m;
        }
        // Forward sweep on the right-hand side, then back substitution; M[0] = M[n-1] = 0.
        let mut d = vec![0.0; n];
        for i in 1..n - 1 {
            let mut rhs = 6.0 * ((y[i + 1] - y[i]) / h(i) - (y[i] - y[i - 1]) / h(i - 1));
            if i > 1 {
                rhs -= h(i - 1) * d[i - 1] * self.inverse_pivot[i - 2];
            }
            d[i] = rhs;
        }
        for i in (1..n - 1).rev() {
            let upper = if i + 1 < n - 1 { h(i) * m[i + 1] } else { 0.0 };
            m[i] = (d[i] - upper) * self.inverse_pivot[i - 1];
        }
        m
    }

    /// The spline through `y` at the increasing points `x` (all within the knots).
    fn evaluate(&self, y: &[f64], x: &[f64]) -> Vec<f64> {
        let t = self.knots;
        let m = self.second_derivatives(y);
        let mut i = 0;
        x.iter()
            .map(|&x| {
                while i + 2 < t.len() && x > t[i + 1] {
                    i += 1;
                }
                let h = t[i + 1] - t[i];
                let a = (t[i + 1] - x) / h;
                let b = (x - t[i]) / h;
                a * y[i]
                    + b * y[i + 1]
                    + ((a * a * a - a) * m[i] + (b * b * b - b) * m[i + 1]) * h * h / 6.0
            })
            .collect()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Stamps at `period` with a deterministic ±20 % jitter and every 7th sample dropped.
    fn jittered(period: f64, count: usize) -> Vec<f64> {
        let mut t = Vec::new();
        for k in 0..count {
            if k % 7 == 3 {
                continue;
            }
            let jitter = 0.2 * ((k as f64 * 2.3).sin());
            t.push((k as f64 + jitter) * period);
        }
        t
    }

    #[test]
    fn a_cubic_is_reproduced_between_the_ends() {
        // A natural spline is exact for a straight line everywhere, and close to a smooth
        // signal away from the ends (O(h⁴) in the interior).
        let t = jittered(0.01, 400);
        let line: Vec<f64> = t.iter().map(|x| 3.0 * x - 1.0).collect();
        let sine: Vec<f64> = t.iter().map(|x| (2.0 * x).sin()).collect();
        let spline = NaturalSpline::new(&t);
        let grid: Vec<f64> = (0..390).map(|k| k as f64 * 0.01).collect();
        for (x, s) in grid.iter().zip(spline.evaluate(&line, &grid)) {
            assert!((s - (3.0 * x - 1.0)).abs() < 1e-12, "{x}: {s}");
        }
        // h ≤ 0.024 across a dropped sample, |sin''''| ≤ 16: the interior error bound
        // (5/384) h⁴ · 16 is 6.9e-8.
        for (x, s) in grid[20..370]
            .iter()
            .zip(&spline.evaluate(&sine, &grid)[20..370])
        {
            assert!((s - (2.0 * x).sin()).abs() < 1e-7, "{x}: {s}");
        }
    }

    #[test]
    fn a_jittered_clock_is_resampled_and_reported() {
        let t = jittered(0.01, 400);
        let q = vec![t.iter().map(|x| (2.0 * x).sin()).collect()];
        let n = t.len();
        let record = ExperimentRecord::new(t, q).unwrap();
        let (uniform, report) = record.on_uniform_clock(&ClockHandling::default()).unwrap();
        assert!(report.resampled);
        assert_eq!(report.samples_in, n);
        // The median interval stays near the nominal period though a seventh is dropped.
        assert!((report.median_period - 0.01).abs() < 0.002, "{report:?}");
        assert!(report.mean_period > 0.0105, "{report:?}");
        assert_eq!(report.samples_out, uniform.len());
        assert!(uniform.sample_period(1e-9).1);
        assert!((uniform.clock_deviation().period - report.period).abs() < 1e-12);
        assert!(report.to_string().starts_with("resampled"), "{report}");
        // A uniform clock is left as it is.
        let (again, report) = uniform
            .clone()
            .on_uniform_clock(&ClockHandling::default())
            .unwrap();
        assert!(!report.resampled);
        assert_eq!(again, uniform);
    }

    #[test]
    fn a_long_gap_or_a_coarse_grid_is_refused_by_name() {
        let mut t: Vec<f64> = (0..50).map(|k| k as f64 * 0.01).collect();
        t[1] = 0.012;
        for x in &mut t[30..] {
            *x += 0.1;
        }
        let record = ExperimentRecord::new(t, vec![vec![0.0; 50]]).unwrap();
        let e = record
            .clone()
            .on_uniform_clock(&ClockHandling::default())
            .unwrap_err();
        assert!(
            matches!(e, IdentifyError::ClockGap { index: 30, .. }),
            "{e:?}"
        );
        assert!(e.to_string().contains("sample 30"), "{e}");
        let coarse = ClockHandling::Resample(ResampleOptions {
            period: Some(0.05),
            max_gap_periods: 100.0,
            ..Default::default()
        });
        let e = record.on_uniform_clock(&coarse).unwrap_err();
        assert!(
            e.to_string().contains("at most the log's mean interval"),
            "{e}"
        );
    }
}
