//! Zero-phase Butterworth low-pass filtering (forward and backward, as `filtfilt`), designed by
//! the bilinear transform with a prewarped cutoff and kept as second-order sections: low
//! cutoffs at kHz sample rates (20 Hz at 5 kHz) would lose the poles to rounding in a single
//! high-order polynomial.

use crate::error::{IdentifyError, require};

/// One biquad `H(z) = (b0 + b1 z⁻¹ + b2 z⁻²) / (1 + a1 z⁻¹ + a2 z⁻²)`.
#[derive(Clone, Copy, Debug, PartialEq)]
struct Section {
    b: [f64; 3],
    a: [f64; 2],
}

impl Section {
    /// The state of the transposed direct form II after a constant input `u` has run forever
    /// (each section has unit gain at DC, so its output is `u` too).
    fn steady_state(&self, u: f64) -> [f64; 2] {
        let s2 = (self.b[2] - self.a[1]) * u;
        [(self.b[1] - self.a[0]) * u + s2, s2]
    }

    fn run(&self, x: &mut [f64], mut s: [f64; 2]) {
        let [b0, b1, b2] = self.b;
        let [a1, a2] = self.a;
        for v in x.iter_mut() {
            let y = b0 * *v + s[0];
            s[0] = b1 * *v - a1 * y + s[1];
            s[1] = b2 * *v - a2 * y;
            *v = y;
        }
    }
}

/// A digital Butterworth low-pass filter.
#[derive(Clone, Debug, PartialEq)]
pub struct ButterworthLowPass {
    sections: Vec<Section>,
    order: usize,
    cutoff_hz: f64,
    sample_rate_hz: f64,
}

impl ButterworthLowPass {
    /// A low-pass of `order` (1 to 20) with its −3 dB point at `cutoff_hz` (0 < cutoff <
    /// sample rate / 2) for signals sampled at `sample_rate_hz`.
    pub fn new(order: usize, cutoff_hz: f64, sample_rate_hz: f64) -> Result<Self, IdentifyError> {
        require(
            (1..=20).contains(&order),
            "Butterworth order",
            order,
            "1 to 20",
        )?;
        require(
            sample_rate_hz.is_finite() && sample_rate_hz > 0.0,
            "sample rate [Hz]",
            sample_rate_hz,
            "a positive number",
        )?;
        require(
            cutoff_hz.is_finite() && cutoff_hz > 0.0 && cutoff_hz < 0.5 * sample_rate_hz,
            "Butterworth cutoff [Hz]",
            cutoff_hz,
            &format!(
                "between 0 and the Nyquist frequency {} Hz",
                0.5 * sample_rate_hz
            ),
        )?;
        let fs2 = 2.0 * sample_rate_hz;
        // Prewarping puts the digital −3 dB point exactly at the cutoff.
        let omega = fs2 * (std::f64::consts::PI * cutoff_hz / sample_rate_hz).tan();
        let mut sections = Vec::new();
        for k in 0..order / 2 {
            // Analog prototype pole in the upper half of the left half-plane.
            let angle = std::f64::consts::PI * (2 * k + order + 1) as f64 / (2 * order) as f64;
            let (re, im) = (omega * angle.cos(), omega * angle.sin());
            // Bilinear transform z = (2fs + s) / (2fs − s).
            let den = (fs2 - re).powi(2) + im * im;
            let zr = (fs2 * fs2 - re * re - im * im) / den;
            let zi = (2.0 * fs2 * im) / den;
            let a1 = -2.0 * zr;
            let a2 = zr * zr + zi * zi;
            let gain = (1.0 + a1 + a2) / 4.0;
            sections.push(Section {
                b: [gain, 2.0 * gain, gain],
                a: [a1, a2],
            });
        }
        if order % 2 == 1 {
            let z = (fs2 - omega) / (fs2 + omega);
            let gain = (1.0 - z) / 2.0;
            sections.push(Section {
                b: [gain, gain, 0.0],
                a: [-z, 0.0],
            });
        }
        Ok(Self {
            sections,
            order,
            cutoff_hz,
            sample_rate_hz,
        })
    }

    /// The filter order.
    pub fn order(&self) -> usize {
        self.order
    }

    /// The −3 dB frequency (Hz).
    pub fn cutoff_hz(&self) -> f64 {
        self.cutoff_hz
    }

    /// The sample rate it was designed for (Hz).
    pub fn sample_rate_hz(&self) -> f64 {
        self.sample_rate_hz
    }

    /// The gain `|H(e^{iω})|` of one pass at `frequency_hz`.
    pub fn gain(&self, frequency_hz: f64) -> f64 {
        let w = 2.0 * std::f64::consts::PI * frequency_hz / self.sample_rate_hz;
        let (c1, s1, c2, s2) = (w.cos(), w.sin(), (2.0 * w).cos(), (2.0 * w).sin());
        self.sections.iter().fold(1.0, |g, s| {
            let num = (s.b[0] + s.b[1] * c1 + s.b[2] * c2).hypot(s.b[1] * s1 + s.b[2] * s2);
            let den = (1.0 + s.a[0] * c1 + s.a[1] * c2).hypot(s.a[0] * s1 + s.a[1] * s2);
            g * num / den
        })
    }

    /// How many samples of odd extension each end gets before the two passes: three periods
    /// of the cutoff, so the transient of the start-up has died out where the data begin.
    pub fn padding(&self, len: usize) -> usize {
        let periods = (3.0 * self.sample_rate_hz / self.cutoff_hz).ceil() as usize;
        periods.max(3 * (2 * self.sections.len() + 1)).min(len - 1)
    }

    /// Filters forward then backward (zero phase, gain squared), with an odd extension at each
    /// end and each pass started in the steady state of its first sample, so constants pass
    /// unchanged and ramps nearly so (the start-up transient of a ramp has decayed through the
    /// padding). Linear in `x`: filtering `τ` and every column of `W` with it keeps
    /// `τ = W p` exact. Signals shorter than 2 samples are returned as they are.
    pub fn filtfilt(&self, x: &[f64]) -> Vec<f64> {
        let n = x.len();
        if n < 2 {
            return x.to_vec();
        }
        let pad = self.padding(n);
        let mut ext = Vec::with_capacity(n + 2 * pad);
        ext.extend((1..=pad).rev().map(|k| 2.0 * x[0] - x[k]));
        ext.extend_from_slice(x);
        ext.extend((1..=pad).map(|k| 2.0 * x[n - 1] - x[n - 1 - k]));
        self.run_pass(&mut ext);
        ext.reverse();
        self.run_pass(&mut ext);
        ext.reverse();
        ext.drain(..pad);
        ext.truncate(n);
        ext
    }

    /// [`Self::filtfilt`] on every column of a row-major block, in place: `buffer` holds
    /// `pad` free rows, the `n` rows of data (`buffer[(pad + k) * width + c]` is sample `k` of
    /// column `c`), and `pad` free rows, with `pad = self.padding(n)`. The same arithmetic per
    /// column as `filtfilt`, so equal to filtering each column alone; the columns are run side
    /// by side because one column's recurrence waits on its previous sample, and the
    /// independent columns fill that wait (and the vector lanes).
    pub(crate) fn filtfilt_padded_columns(&self, buffer: &mut [f64], width: usize, pad: usize) {
        if width == 0 {
            return;
        }
        let rows = buffer.len() / width;
        let n = rows.saturating_sub(2 * pad);
        if n < 2 {
            return;
        }
        let at = |k: usize, c: usize| k * width + c;
        for k in 1..=pad {
            for c in 0..width {
                buffer[at(pad - k, c)] = 2.0 * buffer[at(pad, c)] - buffer[at(pad + k, c)];
                buffer[at(pad + n - 1 + k, c)] =
                    2.0 * buffer[at(pad + n - 1, c)] - buffer[at(pad + n - 1 - k, c)];
            }
        }
        self.run_pass_columns(&mut buffer[..rows * width], width, false);
        self.run_pass_columns(&mut buffer[..rows * width], width, true);
    }

    /// [`Self::run_pass`] on every column of a row-major block, over its rows forward or
    /// `backward`. All sections run on a row before the next row: a block is larger than the
    /// caches, and one sweep over it instead of one per section keeps the traffic to memory
    /// at a single read and write per value. Each section sees the same values in the same
    /// order as in `run_pass` (a section's input at row `k` is the previous section's output
    /// there, and every section starts in the steady state of the block's first row), so
    /// the result is the same to the bit.
    fn run_pass_columns(&self, x: &mut [f64], width: usize, backward: bool) {
        let rows = x.len() / width;
        let first = if backward { rows - 1 } else { 0 };
        let count = self.sections.len();
        // Per section, its two state values of every column: section `i`'s are
        // `states[2 i width ..][..width]` and the next `width`.
        let mut states = vec![0.0; 2 * count * width];
        for (i, section) in self.sections.iter().enumerate() {
            let (s0, s1) = states[2 * i * width..2 * (i + 1) * width].split_at_mut(width);
            let start = &x[first * width..(first + 1) * width];
            for ((s0, s1), &u) in s0.iter_mut().zip(s1.iter_mut()).zip(start) {
                [*s0, *s1] = section.steady_state(u);
            }
        }
        pulp::Arch::new().dispatch(SectionsOnRows {
            sections: &self.sections,
            x,
            states: &mut states,
            width,
            backward,
        });
    }

    /// Samples over which a start-up difference dies out: the impulse response falls as
    /// `ρ^k` (`ρ` the largest pole modulus), below `e^-40` (under a double's rounding) after
    /// `40 / −ln ρ` samples, plus the padding whose odd extension starts each pass. Filtering
    /// a stretch of a signal with this many extra samples on each side gives, on the stretch,
    /// the whole signal's filtered values to rounding.
    pub(crate) fn settling_samples(&self) -> usize {
        let rho = self.largest_pole_modulus();
        (40.0 / -rho.ln()).ceil() as usize + self.padding(usize::MAX)
    }

    /// The slowest decay per sample of the filter's impulse response: the largest pole
    /// modulus (below 1, the filter being stable).
    pub(crate) fn largest_pole_modulus(&self) -> f64 {
        self.sections
            .iter()
            .map(|s| {
                if s.a[1] == 0.0 {
                    s.a[0].abs()
                } else {
                    // A complex pair: |z|² = a2; a real pair: the larger root.
                    let disc = s.a[0] * s.a[0] - 4.0 * s.a[1];
                    if disc < 0.0 {
                        s.a[1].sqrt()
                    } else {
                        0.5 * (s.a[0].abs() + disc.sqrt())
                    }
                }
            })
            .fold(0.0, f64::max)
    }

    fn run_pass(&self, x: &mut [f64]) {
        let start = x[0];
        for s in &self.sections {
            s.run(x, s.steady_state(start));
        }
    }
}

/// The cascade of sections run on every column of a row-major block, row after row, with
/// the states of every section and column: compiled (through `pulp`'s dispatch) for the
/// widest vectors the processor has, as the columns are independent and the loop over them
/// vectorises. Multiplies and adds stay separate at every width (Rust never fuses them), so
/// every processor gives the same bits.
struct SectionsOnRows<'a> {
    sections: &'a [Section],
    x: &'a mut [f64],
    states: &'a mut [f64],
    width: usize,
    backward: bool,
}

impl pulp::WithSimd for SectionsOnRows<'_> {
    type Output = ();

    #[inline(always)]
    fn with_simd<S: pulp::Simd>(self, _simd: S) {
        let Self {
            sections,
            x,
            states,
            width,
            backward,
        } = self;
        let rows = x.len() / width;
        for r in 0..rows {
            let k = if backward { rows - 1 - r } else { r };
            let v = &mut x[k * width..(k + 1) * width];
            for (section, state) in sections.iter().zip(states.chunks_exact_mut(2 * width)) {
                let [b0, b1, b2] = section.b;
                let [a1, a2] = section.a;
                let (s0, s1) = state.split_at_mut(width);
                for ((v, s0), s1) in v.iter_mut().zip(s0.iter_mut()).zip(s1.iter_mut()) {
                    let y = b0 * *v + *s0;
                    *s0 = b1 * *v - a1 * y + *s1;
                    *s1 = b2 * *v - a2 * y;
                    *v = y;
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn filtering_columns_side_by_side_equals_filtering_each_alone_to_the_bit() {
        let filter = ButterworthLowPass::new(8, 40.0, 1000.0).unwrap();
        let (n, width) = (700, 5);
        let signal = |k: usize, c: usize| ((k * (c + 3)) as f64 * 0.37).sin() + 0.01 * k as f64;
        let pad = filter.padding(n);
        let mut block = vec![0.0; (n + 2 * pad) * width];
        for k in 0..n {
            for c in 0..width {
                block[(pad + k) * width + c] = signal(k, c);
            }
        }
        filter.filtfilt_padded_columns(&mut block, width, pad);
        for c in 0..width {
            let alone = filter.filtfilt(&(0..n).map(|k| signal(k, c)).collect::<Vec<_>>());
            for (k, v) in alone.iter().enumerate() {
                assert_eq!(
                    v.to_bits(),
                    block[(pad + k) * width + c].to_bits(),
                    "sample {k} of column {c}"
                );
            }
        }
    }

    #[test]
    fn gain_is_one_at_dc_and_half_power_at_cutoff() {
        for order in [1, 2, 4, 5, 8] {
            let f = ButterworthLowPass::new(order, 20.0, 5000.0).unwrap();
            assert!((f.gain(0.0) - 1.0).abs() < 1e-12, "order {order}");
            assert!(
                (f.gain(20.0) - std::f64::consts::FRAC_1_SQRT_2).abs() < 1e-9,
                "order {order}: {}",
                f.gain(20.0)
            );
            // Butterworth: |H|² = 1/(1 + (Ω/Ωc)^(2n)) in the prewarped frequency.
            let warp = |f: f64| (std::f64::consts::PI * f / 5000.0).tan();
            let expected = 1.0 / (1.0 + (warp(60.0) / warp(20.0)).powi(2 * order as i32)).sqrt();
            assert!((f.gain(60.0) - expected).abs() < 1e-9 * expected.max(1e-3));
        }
    }

    #[test]
    fn zero_phase_passes_ramps_and_slow_sines_and_removes_fast_ones() {
        let fs = 1000.0;
        let f = ButterworthLowPass::new(4, 20.0, fs).unwrap();
        let n = 4000;
        let t: Vec<f64> = (0..n).map(|k| k as f64 / fs).collect();
        let constant = vec![3.0; n];
        assert!(
            f.filtfilt(&constant)
                .iter()
                .all(|v| (v - 3.0).abs() < 1e-12)
        );
        // A ramp starts each pass off its steady state by (delay × slope); three cutoff periods
        // of padding damp that by exp(−3·2π·sin(π/8)) ≈ 8e-4 before the data begin.
        let ramp: Vec<f64> = t.iter().map(|t| 3.0 + 2.0 * t).collect();
        let out = f.filtfilt(&ramp);
        let err = out
            .iter()
            .zip(&ramp)
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-4, "ramp error {err}");
        let err = out[200..3800]
            .iter()
            .zip(&ramp[200..3800])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-9, "interior ramp error {err}");
        let slow: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * t).sin())
            .collect();
        let fast: Vec<f64> = t
            .iter()
            .map(|t| (2.0 * std::f64::consts::PI * 200.0 * t).sin())
            .collect();
        let mixed: Vec<f64> = slow.iter().zip(&fast).map(|(a, b)| a + b).collect();
        let out = f.filtfilt(&mixed);
        // Interior: the 1 Hz sine keeps gain |H(1 Hz)|² ≈ 1 − 1e-10 and no phase; the 200 Hz
        // one is attenuated by |H(200 Hz)|² ≈ 1e-8.
        let err = out[500..3500]
            .iter()
            .zip(&slow[500..3500])
            .map(|(a, b)| (a - b).abs())
            .fold(0.0, f64::max);
        assert!(err < 1e-6, "sine error {err}");
    }

    #[test]
    fn rejects_a_cutoff_above_nyquist() {
        let e = ButterworthLowPass::new(4, 600.0, 1000.0).unwrap_err();
        assert!(
            e.to_string().contains("Butterworth cutoff [Hz] is 600"),
            "{e}"
        );
    }
}
