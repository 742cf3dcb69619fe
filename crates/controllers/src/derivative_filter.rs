//! A filtered derivative `s / (1 + τ_f s)`, discretised by backward Euler with the measured
//! period, so it stays stable for any period and any `τ_f >= 0` (`τ_f = 0` is the plain
//! backward difference). The cascade's inner loop needs it: the derivative of the velocity
//! error is an acceleration, which no sensor measures.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, finite_non_negative};

/// Per-joint filtered derivative with state.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FilteredDerivative<T: Real, const N: usize> {
    time_constant: T,
    previous_input: SVector<T, N>,
    output: SVector<T, N>,
    /// `false` until the first input: the first derivative is 0, not `x / h`.
    primed: bool,
}

impl<T: Real, const N: usize> FilteredDerivative<T, N> {
    /// A filter with time constant `time_constant` \[s\] (finite, `>= 0`), output 0.
    pub fn new(time_constant: T) -> Result<Self, ConfigError> {
        finite_non_negative(time_constant, "derivative filter time constant")?;
        Ok(Self {
            time_constant,
            previous_input: SVector::zeros(),
            output: SVector::zeros(),
            primed: false,
        })
    }

    /// The time constant `τ_f` \[s\].
    pub fn time_constant(&self) -> T {
        self.time_constant
    }

    /// The last output.
    pub fn output(&self) -> &SVector<T, N> {
        &self.output
    }

    /// The last input (zero before the first and after [`reset`](Self::reset)).
    pub fn last_input(&self) -> &SVector<T, N> {
        &self.previous_input
    }

    /// Feeds `input` at `period` \[s\] (`> 0`) after the previous one and returns
    /// `y_k = (τ_f y_{k−1} + x_k − x_{k−1}) / (τ_f + h)`.
    #[inline(always)]
    pub fn update(&mut self, input: &SVector<T, N>, period: T) -> SVector<T, N> {
        if !self.primed {
            self.previous_input = *input;
            self.primed = true;
        }
        let gain = T::one() / (self.time_constant + period);
        self.output = (self.output * self.time_constant + (input - self.previous_input)) * gain;
        self.previous_input = *input;
        self.output
    }

    /// Forgets the state: output 0, next input primes.
    pub fn reset(&mut self) {
        self.previous_input = SVector::zeros();
        self.output = SVector::zeros();
        self.primed = false;
    }
}
