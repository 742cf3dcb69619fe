//! Decimation with a zero-phase anti-alias filter: a Butterworth low-pass at 80 % of the new
//! Nyquist frequency run forward and backward, then every `factor`-th sample. Applied alike to
//! the torques and to every column of `W` ("parallel filtering"), it keeps `τ = W p` exact
//! because it is linear, while it removes the high-frequency noise neither side can model.

use crate::butterworth::ButterworthLowPass;
use crate::error::{IdentifyError, require};

/// Filter-and-downsample by an integer factor.
#[derive(Clone, Debug, PartialEq)]
pub struct Decimator {
    factor: usize,
    filter: Option<ButterworthLowPass>,
}

impl Decimator {
    /// Downsampling by `factor` (1 = none) of signals at `sample_rate_hz`, anti-aliased by a
    /// zero-phase Butterworth of `order`.
    pub fn new(factor: usize, sample_rate_hz: f64, order: usize) -> Result<Self, IdentifyError> {
        require(factor >= 1, "decimation factor", factor, "at least 1")?;
        let filter = if factor == 1 {
            None
        } else {
            let new_nyquist = 0.5 * sample_rate_hz / factor as f64;
            Some(ButterworthLowPass::new(
                order,
                0.8 * new_nyquist,
                sample_rate_hz,
            )?)
        };
        Ok(Self { factor, filter })
    }

    /// The downsampling factor.
    pub fn factor(&self) -> usize {
        self.factor
    }

    /// The anti-alias filter, if any.
    pub fn filter(&self) -> Option<&ButterworthLowPass> {
        self.filter.as_ref()
    }

    /// The number of samples out for `len` in: samples `0, factor, 2·factor, …`.
    pub fn output_len(&self, len: usize) -> usize {
        len.div_ceil(self.factor)
    }

    /// Filters `x` and keeps every `factor`-th sample, starting with the first.
    pub fn apply(&self, x: &[f64]) -> Vec<f64> {
        match &self.filter {
            None => x.to_vec(),
            Some(f) => f.filtfilt(x).into_iter().step_by(self.factor).collect(),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn keeps_slow_signals_and_aliases_nothing() {
        let fs = 1000.0;
        let d = Decimator::new(10, fs, 8).unwrap();
        let n = 5000;
        let slow = |t: f64| (2.0 * std::f64::consts::PI * 2.0 * t).sin();
        // 90 Hz would alias onto 10 Hz at the new 100 Hz rate; the 40 Hz filter removes it.
        let x: Vec<f64> = (0..n)
            .map(|k| {
                let t = k as f64 / fs;
                slow(t) + (2.0 * std::f64::consts::PI * 90.0 * t).sin()
            })
            .collect();
        let y = d.apply(&x);
        assert_eq!(y.len(), d.output_len(n));
        // |H(90 Hz)|² for an 8th-order Butterworth at 40 Hz is about 2e-6 (prewarped ratio
        // 2.44^-32); |1 − H(2 Hz)²| is below 1e-20.
        for (i, v) in y.iter().enumerate().skip(50).take(400) {
            let t = (i * 10) as f64 / fs;
            assert!((v - slow(t)).abs() < 1e-5, "{i}: {v}");
        }
    }
}
