//! The simplest reference: hold a position (the regulation case, and the pose a firmware
//! holds before and after a move).

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, all_finite};
use crate::reference::{Reference, ReferenceSample};

/// Hold `position` at all times, zero velocity and acceleration.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hold<T: Real, const N: usize> {
    position: SVector<T, N>,
}

impl<T: Real, const N: usize> Hold<T, N> {
    /// Holds `position` \[rad\]; it must be finite.
    pub fn new(position: SVector<T, N>) -> Result<Self, ConfigError> {
        all_finite(&position, "hold position")?;
        Ok(Self { position })
    }

    /// The held position.
    pub fn position(&self) -> &SVector<T, N> {
        &self.position
    }
}

impl<T: Real, const N: usize> Reference<T, N> for Hold<T, N> {
    #[inline]
    fn sample(&self, _t: T) -> ReferenceSample<T, N> {
        ReferenceSample::at_rest(self.position)
    }
}
