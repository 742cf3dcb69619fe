//! What every reference trajectory gives the controllers: the desired position, velocity and
//! acceleration at a time, evaluated on the spot (no table, no allocation), so a firmware loop
//! can sample it at whatever instant its measured period lands on.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

/// The desired motion at one instant: `q_d`, `q̇_d`, `q̈_d`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ReferenceSample<T: Real, const N: usize> {
    /// Desired joint positions `q_d` \[rad\].
    pub q: SVector<T, N>,
    /// Desired joint velocities `q̇_d` [rad/s].
    pub qd: SVector<T, N>,
    /// Desired joint accelerations `q̈_d` [rad/s²].
    pub qdd: SVector<T, N>,
}

impl<T: Real, const N: usize> ReferenceSample<T, N> {
    /// Holding still at `q`.
    pub fn at_rest(q: SVector<T, N>) -> Self {
        Self {
            q,
            qd: SVector::zeros(),
            qdd: SVector::zeros(),
        }
    }
}

/// A desired joint trajectory that can be evaluated at any time `t` \[s\].
pub trait Reference<T: Real, const N: usize> {
    /// `q_d(t)`, `q̇_d(t)`, `q̈_d(t)`. Must cost the same at every `t` (the servo step's cost
    /// must not depend on its inputs).
    fn sample(&self, t: T) -> ReferenceSample<T, N>;
}

impl<T: Real, const N: usize, R: Reference<T, N> + ?Sized> Reference<T, N> for &R {
    #[inline]
    fn sample(&self, t: T) -> ReferenceSample<T, N> {
        (**self).sample(t)
    }
}
