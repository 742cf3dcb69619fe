//! The tracking error and the diagonal PD feedback `K_P e + K_D ė` that PD+, VS and (for the
//! check of the cascade's equivalence) the gain design share.

use zerog_dynamics::Real;
use zerog_dynamics::nalgebra::SVector;

use crate::error::{ConfigError, all_gains, finite_non_negative, finite_positive};
use crate::reference::ReferenceSample;

/// `e = q_d − q` and `ė = q̇_d − q̇` (the paper's sign convention).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct TrackingError<T: Real, const N: usize> {
    /// Position error `e` \[rad\].
    pub position: SVector<T, N>,
    /// Velocity error `ė` [rad/s].
    pub velocity: SVector<T, N>,
}

impl<T: Real, const N: usize> TrackingError<T, N> {
    /// The error of the measured `q`, `qd` against `desired`.
    #[inline(always)]
    pub fn new(desired: &ReferenceSample<T, N>, q: &SVector<T, N>, qd: &SVector<T, N>) -> Self {
        Self {
            position: desired.q - q,
            velocity: desired.qd - qd,
        }
    }
}

/// Diagonal PD gains.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PdGains<T: Real, const N: usize> {
    /// `K_P` [N m/rad], finite, `>= 0`.
    pub kp: SVector<T, N>,
    /// `K_D` [N m s/rad], finite, `>= 0`.
    pub kd: SVector<T, N>,
}

impl<T: Real, const N: usize> PdGains<T, N> {
    /// Checks the gains (finite, `>= 0`).
    pub fn validate(&self) -> Result<(), ConfigError> {
        all_gains(&self.kp, "K_P")?;
        all_gains(&self.kd, "K_D")
    }

    /// Gains that place the error dynamics `J ë + K_D ė + K_P e = 0` of each joint, seen as
    /// a single inertia `J` [kg m²], at natural frequency `bandwidth` [rad/s] with damping
    /// ratio `damping`: `K_P = J ω²`, `K_D = 2 ζ J ω`. With `J` the largest inertia the joint
    /// meets (see [`joint_inertia_envelope`](crate::joint_inertia_envelope)), smaller
    /// inertias elsewhere only make the loop faster and more damped.
    pub fn for_bandwidth(
        inertia: &SVector<T, N>,
        bandwidth: T,
        damping: T,
    ) -> Result<Self, ConfigError> {
        all_gains(inertia, "joint inertia")?;
        finite_positive(bandwidth, "bandwidth")?;
        finite_non_negative(damping, "damping ratio")?;
        Ok(Self {
            kp: inertia * (bandwidth * bandwidth),
            kd: inertia * (T::lit(2.0) * damping * bandwidth),
        })
    }

    /// `K_P e + K_D ė`.
    #[inline(always)]
    pub fn torque(&self, error: &TrackingError<T, N>) -> SVector<T, N> {
        self.kp.component_mul(&error.position) + self.kd.component_mul(&error.velocity)
    }
}
