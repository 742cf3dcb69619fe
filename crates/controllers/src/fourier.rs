//! The finite Fourier series of equation (10), corrected (docs/ARCHITECTURE.md, "Errata",
//! items 1 and 2): for joint `i`,
//!
//! ```text
//! q_i(t)  = q_i0 + Σ_l [ a_il/(w_f l) sin(w_f l t) − b_il/(w_f l) cos(w_f l t) ]
//! q̇_i(t)  =        Σ_l [ a_il cos(w_f l t) + b_il sin(w_f l t) ]
//! q̈_i(t)  = w_f    Σ_l l [ −a_il sin(w_f l t) + b_il cos(w_f l t) ]
//! ```
//!
//! with the offset `q_i0` outside the sum (the paper adds it once per harmonic) and the sign of
//! the acceleration's sine term fixed. So `q_i(0) = q_i0 − Σ b_il/(w_f l)`,
//! `q̇_i(0) = Σ a_il`, `q̈_i(0) = w_f Σ l b_il` (eq. 15–17 corrected).

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, all_finite, finite_positive};
use crate::reference::{Reference, ReferenceSample};

/// An `H`-harmonic Fourier trajectory of `N` joints sharing one fundamental `w_f` [rad/s].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FourierTrajectory<T: Real, const N: usize, const H: usize> {
    fundamental: T,
    offset: SVector<T, N>,
    /// Velocity amplitudes `a_il` [rad/s] of the cosines.
    a: [[T; H]; N],
    /// Velocity amplitudes `b_il` [rad/s] of the sines.
    b: [[T; H]; N],
    /// `1 / (w_f l)` and `w_f l`, `l = 1..=H`, computed once.
    inverse_frequency: [T; H],
    frequency: [T; H],
}

/// Conservative peaks of a [`FourierTrajectory`], for checking it against position, velocity
/// and acceleration limits (eq. 12–14): the sum over harmonics of each harmonic's amplitude,
/// which no instant exceeds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FourierPeaks<T: Real, const N: usize> {
    /// `max_t |q_i(t) − q_i0| ≤ Σ_l √(a² + b²) / (w_f l)` \[rad\].
    pub position_amplitude: SVector<T, N>,
    /// `max_t |q̇_i(t)| ≤ Σ_l √(a² + b²)` [rad/s].
    pub velocity: SVector<T, N>,
    /// `max_t |q̈_i(t)| ≤ w_f Σ_l l √(a² + b²)` [rad/s²].
    pub acceleration: SVector<T, N>,
}

impl<T: Real, const N: usize, const H: usize> FourierTrajectory<T, N, H> {
    /// The trajectory with fundamental `fundamental` [rad/s] (finite, `> 0`), position offsets
    /// `offset` \[rad\] and velocity amplitudes `a[i][l-1]`, `b[i][l-1]` [rad/s] (finite).
    pub fn new(
        fundamental: T,
        offset: SVector<T, N>,
        a: [[T; H]; N],
        b: [[T; H]; N],
    ) -> Result<Self, ConfigError> {
        finite_positive(fundamental, "Fourier fundamental frequency")?;
        all_finite(&offset, "Fourier offset")?;
        for (what, coefficients) in [("Fourier coefficient a", &a), ("Fourier coefficient b", &b)] {
            for (joint, row) in coefficients.iter().enumerate() {
                if row.iter().any(|x| !x.is_finite()) {
                    return Err(ConfigError::NotFinite {
                        what,
                        joint: Some(joint),
                    });
                }
            }
        }
        let frequency = core::array::from_fn(|l| fundamental * T::lit((l + 1) as f64));
        let trajectory = Self {
            fundamental,
            offset,
            a,
            b,
            inverse_frequency: core::array::from_fn(|l| T::one() / frequency[l]),
            frequency,
        };
        trajectory.check_peaks()?;
        Ok(trajectory)
    }

    /// Refuses finite coefficients whose trajectory is not (a fundamental so small, or
    /// amplitudes so large, that `a/(w_f l)`, `w_f l a` or the sum overflows): the peaks bound
    /// every sample, so finite peaks and offset-plus-amplitude make every sample finite.
    fn check_peaks(&self) -> Result<(), ConfigError> {
        let peaks = self.peaks();
        all_finite(
            &peaks.velocity,
            "Fourier peak velocity (the coefficients overflow)",
        )?;
        all_finite(
            &peaks.acceleration,
            "Fourier peak acceleration (w_f l times the coefficients overflows)",
        )?;
        all_finite(
            &(self.offset.abs() + peaks.position_amplitude),
            "Fourier peak position (the coefficients over w_f l overflow)",
        )
    }

    /// As [`new`](Self::new), with the offset chosen so that `q(0) = start` (eq. 15 corrected:
    /// `q_i0 = start_i + Σ_l b_il / (w_f l)`).
    pub fn starting_at(
        fundamental: T,
        start: SVector<T, N>,
        a: [[T; H]; N],
        b: [[T; H]; N],
    ) -> Result<Self, ConfigError> {
        let mut trajectory = Self::new(fundamental, start, a, b)?;
        for i in 0..N {
            for l in 0..H {
                trajectory.offset[i] += b[i][l] * trajectory.inverse_frequency[l];
            }
        }
        all_finite(&trajectory.offset, "Fourier offset")?;
        trajectory.check_peaks()?;
        Ok(trajectory)
    }

    /// The same trajectory in another scalar type (designed in `f64`, run in `f32`).
    pub fn cast<U: Real>(&self) -> FourierTrajectory<U, N, H> {
        let c = |x: T| U::lit(x.to_f64());
        let fundamental = c(self.fundamental);
        let frequency = core::array::from_fn(|l| fundamental * U::lit((l + 1) as f64));
        FourierTrajectory {
            fundamental,
            offset: self.offset.map(c),
            a: self.a.map(|row| row.map(c)),
            b: self.b.map(|row| row.map(c)),
            inverse_frequency: core::array::from_fn(|l| U::one() / frequency[l]),
            frequency,
        }
    }

    /// The fundamental frequency `w_f` [rad/s].
    pub fn fundamental(&self) -> T {
        self.fundamental
    }

    /// The period `2π / w_f` \[s\].
    pub fn period(&self) -> T {
        T::two_pi() / self.fundamental
    }

    /// The offsets `q_i0` \[rad\].
    pub fn offset(&self) -> &SVector<T, N> {
        &self.offset
    }

    /// Conservative peaks of position (about the offset), velocity and acceleration.
    pub fn peaks(&self) -> FourierPeaks<T, N> {
        let mut peaks = FourierPeaks {
            position_amplitude: SVector::zeros(),
            velocity: SVector::zeros(),
            acceleration: SVector::zeros(),
        };
        for i in 0..N {
            for l in 0..H {
                let amplitude = (self.a[i][l] * self.a[i][l] + self.b[i][l] * self.b[i][l]).sqrt();
                peaks.position_amplitude[i] += amplitude * self.inverse_frequency[l];
                peaks.velocity[i] += amplitude;
                peaks.acceleration[i] += amplitude * self.frequency[l];
            }
        }
        peaks
    }
}

impl<T: Real, const N: usize, const H: usize> Reference<T, N> for FourierTrajectory<T, N, H> {
    #[inline]
    fn sample(&self, t: T) -> ReferenceSample<T, N> {
        let mut sines = [T::zero(); H];
        let mut cosines = [T::zero(); H];
        fourier_harmonics(self.fundamental * t, &mut sines, &mut cosines);
        let mut out = ReferenceSample::at_rest(self.offset);
        for i in 0..N {
            let [q, qd, qdd] = fourier_joint(
                &self.a[i],
                &self.b[i],
                &sines,
                &cosines,
                &self.inverse_frequency,
                &self.frequency,
            );
            out.q[i] += q;
            out.qd[i] = qd;
            out.qdd[i] = qdd;
        }
        out
    }
}

/// `sin(l θ)` and `cos(l θ)` for `l = 1, 2, …` into `sines` and `cosines` (as many as the
/// shorter holds), `θ = w_f t`: one sin_cos, then the angle-addition recurrence for the higher
/// harmonics, H times cheaper than H calls, with a round-off that grows only linearly in `l`
/// (H is ~5). The dynamics crate's kernel costs the same at every angle (the C library's does
/// not).
#[inline(always)]
pub fn fourier_harmonics<T: Real>(angle: T, sines: &mut [T], cosines: &mut [T]) {
    let (s1, c1) = angle.joint_sin_cos();
    let (mut s, mut c) = (s1, c1);
    for (sine, cosine) in sines.iter_mut().zip(cosines.iter_mut()) {
        *sine = s;
        *cosine = c;
        (s, c) = (s * c1 + c * s1, c * c1 - s * s1);
    }
}

/// Eq. (10) for one joint: `[q − q_0, q̇, q̈]` from its velocity amplitudes `a`, `b`, the
/// harmonics' `sines` and `cosines` ([`fourier_harmonics`]), `1/(w_f l)` and `w_f l`. The one
/// evaluation of the series: [`FourierTrajectory`] and identify's excitation trajectory both
/// call it. Iterators, not indices: no bounds check, so no panic path in a servo step.
#[inline(always)]
pub fn fourier_joint<T: Real>(
    a: &[T],
    b: &[T],
    sines: &[T],
    cosines: &[T],
    inverse_frequency: &[T],
    frequency: &[T],
) -> [T; 3] {
    let (mut q, mut qd, mut qdd) = (T::zero(), T::zero(), T::zero());
    let terms = a.iter().zip(b).zip(sines.iter().zip(cosines));
    for (((&a, &b), (&s, &c)), (&inverse, &w)) in terms.zip(inverse_frequency.iter().zip(frequency))
    {
        q += (a * s - b * c) * inverse;
        qd += a * c + b * s;
        qdd += (b * c - a * s) * w;
    }
    [q, qd, qdd]
}
