//! A rest-to-rest point-to-point move along the quintic `s(τ) = 10τ³ − 15τ⁴ + 6τ⁵`: zero
//! velocity and acceleration at both ends, so the feedforward torque starts and ends without a
//! step. Before the move it holds the start, after it the goal.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, all_finite, finite, finite_positive};
use crate::reference::{Reference, ReferenceSample};

/// All joints move together from `start` to `goal` over `[start_time, start_time + duration]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct QuinticMove<T: Real, const N: usize> {
    start: SVector<T, N>,
    delta: SVector<T, N>,
    start_time: T,
    duration: T,
}

impl<T: Real, const N: usize> QuinticMove<T, N> {
    /// A move from `start` to `goal` \[rad\], beginning at `start_time` \[s\] and lasting
    /// `duration` \[s\] (finite, `> 0`).
    pub fn new(
        start: SVector<T, N>,
        goal: SVector<T, N>,
        start_time: T,
        duration: T,
    ) -> Result<Self, ConfigError> {
        all_finite(&start, "quintic start position")?;
        all_finite(&goal, "quintic goal position")?;
        finite(start_time, "quintic start time")?;
        finite_positive(duration, "quintic duration")?;
        let sample = Self {
            start,
            delta: goal - start,
            start_time,
            duration,
        };
        // Finite ends whose move is not (|goal − start| or its speed over a tiny duration
        // overflows) are refused: with these peaks finite, every sample is.
        all_finite(&sample.delta, "quintic move goal − start (overflows)")?;
        all_finite(
            &sample.peak_velocity(),
            "quintic peak velocity (|goal − start| / duration overflows)",
        )?;
        all_finite(
            &sample.peak_acceleration(),
            "quintic peak acceleration (|goal − start| / duration² overflows)",
        )?;
        Ok(sample)
    }

    /// The peak speed of each joint, `15/8 |Δq| / T` (at mid-move).
    pub fn peak_velocity(&self) -> SVector<T, N> {
        self.delta.abs() * (T::lit(15.0 / 8.0) / self.duration)
    }

    /// The peak acceleration of each joint, `10/√3 |Δq| / T²` (at `τ = ½ ∓ √3/6`).
    pub fn peak_acceleration(&self) -> SVector<T, N> {
        let ten_over_root_three = T::lit(10.0) / T::lit(3.0).sqrt();
        self.delta.abs() * (ten_over_root_three / (self.duration * self.duration))
    }
}

impl<T: Real, const N: usize> Reference<T, N> for QuinticMove<T, N> {
    #[inline]
    fn sample(&self, t: T) -> ReferenceSample<T, N> {
        // Clamping τ (rather than branching on before/during/after) keeps the cost the same at
        // every t, and s'(0) = s'(1) = s''(0) = s''(1) = 0 makes the clamp exact.
        let tau = ((t - self.start_time) / self.duration)
            .max(T::zero())
            .min(T::one());
        let tau2 = tau * tau;
        let tau3 = tau2 * tau;
        let s = tau3 * (T::lit(10.0) + tau * (T::lit(-15.0) + tau * T::lit(6.0)));
        let ds = tau2 * (T::lit(30.0) + tau * (T::lit(-60.0) + tau * T::lit(30.0)));
        let dds = tau * (T::lit(60.0) + tau * (T::lit(-180.0) + tau * T::lit(120.0)));
        let inv = T::one() / self.duration;
        ReferenceSample {
            q: self.start + self.delta * s,
            qd: self.delta * (ds * inv),
            qdd: self.delta * (dds * inv * inv),
        }
    }
}
